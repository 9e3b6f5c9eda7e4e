"""Motion planning of PCC arms among obstacles (000's SoftSim; docs/planning.md).

`arm` (PlanarArm: the band of a planar arm) and `band` (000's collision test against line
segments), `spatial` (SpatialArm: 004's arm as a tube against spheres), `motion` (free states
and certified motions), `planners` (OMPL's RRT, RRT-Connect, RRT*), `feasibility` (the
exhaustive grid), `goals`, `path`, `scene`, `query`, `table` (000's table), `softsim`, `draw`.
"""

from mjsoft.planning.arm import PlanarArm, as_obstacles
from mjsoft.planning.spatial import SpatialArm

__all__ = ["PlanarArm", "SpatialArm", "as_obstacles"]
