"""Route planning: free-space costs, DRPP -> ATSP -> STSP transforms, solvers, and the store planner."""
