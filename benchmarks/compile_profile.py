"""Where numba's compile time goes on a command: per function, per compiler pass.

Runs a siro CLI command in this process with numba's event API listening
(``numba:compile`` per dispatcher and signature, ``numba:run_pass`` per compiler pass)
and the LLVM stages of numba's native lowering wrapped (:data:`STAGES`, numba 0.68's
internals), and splits the process CPU time into *exclusive* slices: a caller's type
inference compiles its callees inside itself, so each slice goes to the innermost
function and stage open at that moment. Results in ``benchmarks/README.md``.

    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/compile_profile.py -- \
        simulate --theta0 2.5 --psi0 0 --duration 20 --out /tmp/x.csv

``--json FILE`` writes every number; the table goes to stdout.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
import time
from typing import Any

from numba.core import event


class Timeline(event.Listener):
    """Exclusive time of each open event, innermost first."""

    def __init__(self) -> None:
        self.stack: list[tuple[str, str]] = []
        self.last = time.process_time()
        self.exclusive: collections.Counter[tuple[str, str]] = collections.Counter()
        self.inclusive: collections.Counter[str] = collections.Counter()
        self.opened: dict[int, float] = {}
        self.compiles: collections.Counter[str] = collections.Counter()
        self.signatures: collections.defaultdict[str, list[str]] = collections.defaultdict(list)

    def _tick(self) -> None:
        # CPU time of the process: the machine is shared, and numba compiles in one
        # thread while the other waits
        now = time.process_time()
        if self.stack:
            self.exclusive[self.stack[-1]] += now - self.last
        else:
            self.exclusive[("(outside numba compilation)", "(outside numba compilation)")] += now - self.last
        self.last = now

    def on_start(self, ev: event.Event) -> None:
        self._tick()
        if ev.kind == "numba:compile":
            dispatcher = ev.data["dispatcher"]
            name = f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__qualname__}"
            self.stack.append((name, "(compile, outside passes)"))
            self.opened[id(ev.data)] = time.process_time()
            self.compiles[name] += 1
            self.signatures[name].append(str(ev.data["args"]))
        elif ev.kind == "numba:run_pass":
            name = self.stack[-1][0] if self.stack else ev.data["qualname"]
            self.stack.append((name, ev.data["name"].split(" [")[0]))
        else:  # a stage of the native lowering (see _patch_stages)
            name = self.stack[-1][0] if self.stack else "(none)"
            self.stack.append((name, ev.kind))

    def on_end(self, ev: event.Event) -> None:
        self._tick()
        top = self.stack.pop()
        if ev.kind == "numba:compile":
            self.inclusive[top[0]] += time.process_time() - self.opened.pop(id(ev.data))


#: The stages of ``native_lowering`` timed apart: (class, method, label).
STAGES = (
    ("numba.core.lowering:Lower", "lower", "lowering: numba IR -> LLVM IR"),
    ("numba.core.codegen:CPUCodeLibrary", "_optimize_functions", "llvm: function passes"),
    ("numba.core.codegen:CPUCodeLibrary", "_optimize_final_module", "llvm: module passes (whole linked subtree)"),
    ("numba.core.codegen:JITCodeLibrary", "_finalize_specific", "llvm: machine code (MCJIT)"),
    ("numba.core.codegen:CPUCodeLibrary", "serialize_using_object_code", "cache: serialize"),
    ("numba.core.codegen:CPUCodeLibrary", "finalize", "llvm: link + verify"),
)


class _Stage:
    """Stands in for a numba event: the listener reads ``kind`` only."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.data: dict[str, Any] = {}


def _patch_stages(timeline: Timeline) -> None:
    """Wrap each of :data:`STAGES` so that it opens and closes a slice of its own."""
    import functools
    import importlib

    for where, method, label in STAGES:
        module, cls = where.split(":")
        owner = getattr(importlib.import_module(module), cls)
        original = getattr(owner, method)

        def wrapped(*args: Any, _original: Any = original, _label: str = label, **kwargs: Any) -> Any:
            stage = _Stage(_label)
            timeline.on_start(stage)
            try:
                return _original(*args, **kwargs)
            finally:
                timeline.on_end(stage)

        setattr(owner, method, functools.wraps(original)(wrapped))


def main() -> None:
    """Run the command under the listener and print the slices."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", help="write every number here")
    parser.add_argument("--top", type=int, default=25)
    parser.add_argument("command", nargs=argparse.REMAINDER, help="siro's arguments (after --)")
    options = parser.parse_args()
    arguments = [a for a in options.command if a != "--"] or [
        "simulate", "--theta0", "2.5", "--psi0", "0", "--duration", "20", "--out", "/tmp/compile_profile.csv"]
    timeline = Timeline()
    _patch_stages(timeline)
    started, cpu = time.perf_counter(), time.process_time()
    with event.install_listener("numba:compile", timeline), event.install_listener("numba:run_pass", timeline):
        from siro.cli.app import app

        try:
            app(arguments, standalone_mode=False)
        except SystemExit:
            pass
        timeline._tick()
    total, cpu = time.perf_counter() - started, time.process_time() - cpu
    by_function: collections.Counter[str] = collections.Counter()
    by_pass: collections.Counter[str] = collections.Counter()
    for (name, stage), seconds in timeline.exclusive.items():
        by_function[name] += seconds
        by_pass[stage] += seconds
    report: dict[str, Any] = {
        "arguments": arguments, "total_wall_s": total, "total_cpu_s": cpu,
        "compiled_functions": len(timeline.compiles), "compilations": sum(timeline.compiles.values()),
        "by_function_exclusive_s": dict(by_function.most_common()),
        "by_function_inclusive_s": dict(timeline.inclusive.most_common()),
        "by_pass_s": dict(by_pass.most_common()),
        "compilations_per_function": dict(timeline.compiles.most_common()),
        "signatures": dict(timeline.signatures),
    }
    print(f"total {total:.1f} s wall, {cpu:.1f} s CPU; {report['compilations']} compilations of {report['compiled_functions']} functions")
    print("\nby pass (exclusive CPU s):")
    for stage, seconds in by_pass.most_common(options.top):
        print(f"  {seconds:8.2f}  {stage}")
    print("\nby function (exclusive CPU s; inclusive = with its callees' compilation):")
    for name, seconds in by_function.most_common(options.top):
        print(f"  {seconds:8.2f}  incl {timeline.inclusive.get(name, 0.0):8.2f}  x{timeline.compiles.get(name, 0)}  {name}")
    if options.json:
        with open(options.json, "w") as handle:
            json.dump(report, handle, indent=1)


if __name__ == "__main__":
    sys.exit(main())
