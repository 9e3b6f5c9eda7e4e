"""The reference arms shipped in models/, found by name or by path."""

from __future__ import annotations

from pathlib import Path

from mjsoft.spec import ArmSpec, SpecError, load_spec

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
REFERENCE_ARMS = ("80-65-50", "80-65-35", "80-50-35", "80", "65", "50", "35", "spatial-2seg")


def resolve_spec_path(name_or_path: str | Path) -> Path:
    """A path to a spec file, or the name of a reference arm ("80-65-50")."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return path
    candidate = MODELS_DIR / f"{name_or_path}.toml"
    if candidate.exists():
        return candidate
    raise SpecError(f"{name_or_path}: neither a spec file nor a reference arm "
                    f"(reference arms: {', '.join(REFERENCE_ARMS)})")


def load_arm(name_or_path: str | Path) -> ArmSpec:
    return load_spec(resolve_spec_path(name_or_path))
