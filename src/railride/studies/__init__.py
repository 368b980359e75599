"""Parameter studies and Monte Carlo on Dask: study files (`schema`), cases, groups and tasks
(`expand`, `grid`), the task run in a worker (`task`), execution and outputs (`execute`, `store`,
`plots`). docs/studies.md describes the file format and the outputs."""

from railride.studies.execute import Outcome, cluster, execute
from railride.studies.expand import Plan, plan

__all__ = ["Outcome", "Plan", "cluster", "execute", "plan"]
