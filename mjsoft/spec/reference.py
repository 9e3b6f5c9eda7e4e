"""The reference arms (models/) and task files (tasks/) shipped with mjsoft, found by name or by path.

The top-level models/ and tasks/ of a checkout are the source; a built wheel carries copies
of them as mjsoft/data/models and mjsoft/data/tasks (pyproject.toml maps them there), so that
`mjsoft spec 80-65-50` or `mjsoft dataset smoke` work from any folder after `pip install .`.
"""

from __future__ import annotations

from pathlib import Path

from mjsoft.spec.arm import ArmSpec, SpecError, load_spec

_PACKAGE = Path(__file__).resolve().parent.parent


def data_dir(kind: str) -> Path:
    """The shipped folder `kind` ("models" or "tasks"): the installed copy, else the checkout's."""
    installed = _PACKAGE / "data" / kind
    return installed if installed.is_dir() else _PACKAGE.parent / kind


MODELS_DIR = data_dir("models")
TASKS_DIR = data_dir("tasks")
REFERENCE_ARMS = ("80-65-50", "80-65-35", "80-50-35", "80", "65", "50", "35", "spatial-2seg", "003-arm")


def reference_tasks() -> list[str]:
    """Names of the shipped task files (tasks/NAME.toml)."""
    return sorted(p.stem for p in TASKS_DIR.glob("*.toml"))


def _resolve(name_or_path: str | Path, folder: Path, what: str, shipped: str, names) -> Path:
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return path
    candidate = folder / f"{name_or_path}.toml"
    if candidate.exists():
        return candidate
    raise SpecError(f"{name_or_path}: neither a {what} file nor a {shipped} ({shipped}s: {', '.join(names)})")


def resolve_spec_path(name_or_path: str | Path) -> Path:
    """A path to a spec file, or the name of a reference arm ("80-65-50")."""
    return _resolve(name_or_path, MODELS_DIR, "spec", "reference arm", REFERENCE_ARMS)


def resolve_task_path(name_or_path: str | Path) -> Path:
    """A path to a task file, or the name of a shipped one ("experiment1" for tasks/experiment1.toml)."""
    return _resolve(name_or_path, TASKS_DIR, "task", "shipped task", reference_tasks())


def load_arm(name_or_path: str | Path) -> ArmSpec:
    return load_spec(resolve_spec_path(name_or_path))
