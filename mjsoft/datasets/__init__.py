"""Synthetic sweep datasets: task files, the builder, its backends, Algorithm 1 (stitching)."""

from mjsoft.datasets.arrays import read_npz, write_npz
from mjsoft.datasets.builder import BuildReport, DatasetError, build_dataset, make_jobs, read_manifest
from mjsoft.datasets.stitching import StitchPlan, stitch, stitch_plan
from mjsoft.datasets.task import DatasetTask, load_task, task_from_dict

__all__ = ["BuildReport", "DatasetError", "DatasetTask", "StitchPlan", "build_dataset", "load_task", "make_jobs",
           "read_manifest", "read_npz", "stitch", "stitch_plan", "task_from_dict", "write_npz"]
