"""Route planning over shelf sides: DRPP -> ATSP (Laporte) -> STSP (3-node transform) -> solve -> decode.

Costs are integers (the store planner uses millimetres). Entry points: :func:`solve_atsp` for any ATSP cost
matrix, :func:`drpp_to_atsp` / :func:`tour_to_arc_order` for a rural postman problem given as required arcs
and a connection matrix; readers for TSPLIB (:func:`read_atsp`) and Campos DRPP (:func:`read_drpp`) files.
"""

from .campos import DrppInstance as DrppInstance
from .campos import read_drpp as read_drpp
from .drpp import DrppAtsp as DrppAtsp
from .drpp import drpp_to_atsp as drpp_to_atsp
from .drpp import tour_to_arc_order as tour_to_arc_order
from .solve import parse_solver as parse_solver
from .solve import solve_atsp as solve_atsp
from .solvers.base import SolveResult as SolveResult
from .solvers.base import SolverKind as SolverKind
from .solvers.base import SolverParams as SolverParams
from .tsplib import AtspInstance as AtspInstance
from .tsplib import read_atsp as read_atsp
