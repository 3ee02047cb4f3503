"""Settings the client passes (`initializationOptions`, `workspace/configuration` section
`gddl`): the same shape as the VS Code extension's `gddl.*` settings."""
from __future__ import annotations

import os
from dataclasses import dataclass, replace
from typing import Any

DEFAULT_EXCLUDE = ("**/node_modules/**", "**/.*/**")


@dataclass(frozen=True)
class Settings:
    debounce_ms: int = 300
    samples: int = 200
    seed: int = 0
    exclude: tuple[str, ...] = DEFAULT_EXCLUDE
    show_report: bool = True      # open the Markdown report of a plan (window/showDocument)
    planner: tuple[tuple[str, object], ...] = ()   # planner settings (planner.settings names), validated by the job
    show_messages: bool = True    # tell a plan's outcome with window/showMessage
    package_path: tuple[str, ...] = ()   # folders searched first for package:// packages


def _int(value: Any, default: int, low: int, high: int) -> int:
    try:
        v = int(value)
    except (TypeError, ValueError):
        return default
    return min(max(v, low), high)


def from_options(options: Any, base: Settings = Settings()) -> Settings:
    """Settings from a client's JSON object; unknown or malformed values keep `base`."""
    if not isinstance(options, dict):
        return base
    diagnostics = options.get("diagnostics") if isinstance(options.get("diagnostics"), dict) else {}
    plan = options.get("plan") if isinstance(options.get("plan"), dict) else {}
    exclude = options.get("exclude")
    packages = options.get("packagePath")
    if isinstance(packages, str):
        packages = packages.split(os.pathsep)
    return replace(
        base,
        debounce_ms=_int(diagnostics.get("debounceMs", base.debounce_ms), base.debounce_ms, 0, 10_000),
        samples=_int(plan.get("samples", base.samples), base.samples, 1, 100_000),
        seed=_int(plan.get("seed", base.seed), base.seed, 0, 2**31 - 1),
        exclude=tuple(str(x) for x in exclude) if isinstance(exclude, list) else base.exclude,
        show_report=plan["showReport"] if isinstance(plan.get("showReport"), bool) else base.show_report,
        show_messages=plan["showMessages"] if isinstance(plan.get("showMessages"), bool) else base.show_messages,
        package_path=tuple(str(x) for x in packages if x) if isinstance(packages, list) else base.package_path,
        planner=_planner(plan, base.planner))


# editor setting (gddl.plan.*) -> planner setting; lengths are GDDL quantities ("0.2mm")
_PLANNER_KEYS = {"contactThreshold": "contact_threshold", "closingTolerance": "tolerance",
                 "sweepStep": "sweep_step", "coneEdges": "cone_edges", "contactModel": "contact_model"}


def _planner(plan: dict, base: tuple) -> tuple[tuple[str, object], ...]:
    out = dict(base)
    for key, name in _PLANNER_KEYS.items():
        value = plan.get(key)
        if isinstance(value, (str, int)) and not isinstance(value, bool) and str(value).strip():
            out[name] = value
    return tuple(sorted(out.items()))
