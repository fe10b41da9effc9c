"""Studies at scale: many planners × workplaces × starts × keys × targets, run on a laptop or a
cluster unchanged, resumable, one Parquet file per finished task (docs/studies.md).

>>> import arnold_ccpp as ac
>>> study = ac.Study(workplaces=[ac.Workplace(5, 5, 1)], planners=[ac.Sweep()], starts=2)
>>> len(study.tasks())
2
"""

from .executors import RayExecutor
from .spec import load_spec
from .storage import read_results
from .study import RunReport, Study, StudyError, random_starts, run_tasks, summarize
from .tasks import METRICS, WALL_COLUMNS, Task, WorkplaceSource, plan_task, run_task

__all__ = [
    "METRICS",
    "WALL_COLUMNS",
    "RayExecutor",
    "RunReport",
    "Study",
    "StudyError",
    "Task",
    "WorkplaceSource",
    "load_spec",
    "plan_task",
    "random_starts",
    "read_results",
    "run_task",
    "run_tasks",
    "summarize",
]
