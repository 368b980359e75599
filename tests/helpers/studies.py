"""Study files shared by the studies tests: a short bump scenario, metrics, a 3 × 3 sweep."""


def bump_scenario(name: str = "short-bump", speeds: str = "[20.0, 40.0]", at: bool = True) -> str:
    """A 2 s run of seed-001 over the (1 − cos) bump of seed 001 (H = 0.03 m, L = 1 m) at
    `speeds` (m/s, TOML list), the car-body centre's displacement and acceleration recorded."""
    position = "at = [0.0, 0.0]\n" if at else ""
    return f"""
name = "{name}"
vehicle = "seed-001"
speeds = {speeds}
duration = 2.0
time_step = 0.001

[[irregularities]]
type = "cosine_bump"
height = 0.03
length = 1.0

[[outputs]]
name = "car_body_centre"
body = "car_body"
{position}quantities = ["displacement", "acceleration"]
"""


SCENARIO = bump_scenario()

# the smallest study of SCENARIO saved beside it as s.toml
STUDY = """
name = "study"
scenario = "s.toml"
[metrics]
peak = "channels.car_body_centre_displacement.peak"
"""

METRICS = """
[metrics]
wz = "channels.car_body_centre_acceleration.sperling.per_line_seed001"
a_w = "channels.car_body_centre_acceleration.iso2631_en12299.a_w"
peak = "channels.car_body_centre_displacement.peak"
"""

SWEEP = (
    """
name = "sweep"
scenario = "short.toml"

[grid]
"vehicle.secondary.vertical_damping" = [5.0e4, 1.0e5, 2.0e5]
speeds = [20.0, 30.0, 40.0]
"""
    + METRICS
)
