"""Names of the elements of a generated arm: every other module finds bodies, sites, joints,
tendons and actuators through these, never by index arithmetic."""

from __future__ import annotations


def body_name(segment: int, plate: int) -> str:
    return f"s{segment}_p{plate}"



def joint_names(segment: int, index: int, layout: str, axial: bool = True) -> list[str]:
    """The joints between plates index-1 and index: the axial slide (unless the segment is
    inextensible), then the bending hinge(s)."""
    stem = f"s{segment}_j{index}"
    bends = [f"{stem}_bend"] if layout == "planar" else [f"{stem}_bend_x", f"{stem}_bend_y"]
    return ([f"{stem}_axial"] if axial else []) + bends


def site_name(segment: int, plate: int, actuator: int | None = None) -> str:
    """Marker site at the plate centre, or the actuator's routing site on that plate."""
    base = f"s{segment}_p{plate}"
    return base if actuator is None else f"{base}_a{actuator}"


def pressure_tendon_name(segment: int, actuator: int) -> str:
    return f"s{segment}_a{actuator}"


def drag_body_name(body: str, k: int) -> str:
    """The k-th drag box (a weightless proxy body, mjsoft.build.fluid) of a body."""
    return f"{body}_drag{k}"


def actuator_name(segment: int, actuator: int) -> str:
    return f"s{segment}_a{actuator}"


BASE_BODY = body_name(0, 0)
BASE_JOINT = "base"
TIP_SITE = "tip"
