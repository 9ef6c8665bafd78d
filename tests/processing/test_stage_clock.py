"""StageClock: nested stages charge every interval to the innermost one, so the stages add up to the wall time."""

from retailmap.processing.stage_clock import StageClock


class FakeClock:
    """A clock that advances only when told to."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_nested_generators_are_charged_exclusively():
    """Decoding inside admission: decode gets its pulls, admission the rest, the consumer's time goes to neither."""
    t = FakeClock()
    clock = StageClock(t)

    def decoder():
        for i in range(3):
            t.now += 2.0  # decoding a frame
            yield i

    def admit(frames):
        for f in frames:
            t.now += 0.5  # checking it
            yield f

    got = []
    for f in clock.timed(admit(clock.timed(decoder(), "decode")), "admission"):
        got.append(f)
        t.now += 10.0  # the consumer's own work, not a stage here
        with clock.stage("placement"):
            t.now += 1.0
    assert got == [0, 1, 2]
    assert clock.seconds() == {"decode": 6.0, "admission": 1.5, "placement": 3.0}


def test_added_seconds_and_same_name_nesting():
    """Seconds from workers add up; a stage nested in one of the same name is not counted twice."""
    t = FakeClock()
    clock = StageClock(t)
    clock.add("sift", 1.25)
    clock.add("sift", 0.75)
    with clock.stage("admission"):
        t.now += 1.0
        with clock.stage("admission"):
            t.now += 2.0
    assert clock.seconds() == {"sift": 2.0, "admission": 3.0}
