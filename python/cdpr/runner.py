"""A fixed-rate control loop between a controller and a machine (:class:`cdpr.hardware.Hardware`).

Each period: read the machine, step the controller on the reference, write the command. On a
machine that runs on the wall clock (``hardware.realtime``) the loop keeps a monotonic schedule:
it sleeps until shortly before each deadline, then spins to it. A simulation (``realtime=False``)
runs as fast as the computer allows. Every step's measurement, reference, estimate, command, flags
and timing are recorded in preallocated arrays, and written to an MCAP log when the run ends
(``cdpr.log``), whatever ended it.

What ends a run, and what it leaves behind:

- the reference ends, or ``duration`` is reached: ``stop_reason="completed"``;
- Ctrl-C (``KeyboardInterrupt``): the drives go to their safe state, ``"interrupted"``;
- the controller's ``safe_stop`` flag (an FK miss streak, a NaN): safe state, ``"controller safe stop"``;
- more overruns than ``max_overruns``, or one overrun with ``overrun="stop"``: safe state, ``"overruns"``;
- a step that stalls longer than ``watchdog`` seconds: the watchdog thread puts the drives in their
  safe state, ``"watchdog"``;
- an exception from the controller or the machine: safe state, then the exception is raised again
  with the report attached as ``exc.report`` (the log is written first).
"""

from __future__ import annotations

import gc
import math
import os
import threading
import time as _time
import warnings
from dataclasses import dataclass

import numpy as np

from . import _core
from ._core import Motion
from .errors import InvalidInputError

__all__ = ["LoopRunner", "RunReport", "OVERRUN_POLICIES"]

#: What the runner does when a step ends after the next deadline.
OVERRUN_POLICIES = ("warn", "skip", "stop")


@dataclass(frozen=True)
class RunReport:
    """Timing and outcome of one run. Times are in seconds; period errors are the lateness of each
    step's start against its deadline (NaN when the machine is not paced: a simulation run as fast
    as possible)."""

    steps: int
    rate: float
    paced: bool
    overruns: int
    skipped: int
    period_error_p50: float
    period_error_p99: float
    period_error_max: float
    jitter: float
    compute_p50: float
    compute_p99: float
    compute_max: float
    controller_p50: float
    controller_p99: float
    controller_share: float
    position_error_max: float
    position_error_rms: float
    stop_reason: str
    log: str | None

    @property
    def completed(self) -> bool:
        return self.stop_reason == "completed"

    def summary(self) -> str:
        us = 1e6

        def f(x):
            return "n/a" if x != x else f"{x * us:9.1f} µs"

        lines = [
            f"steps           {self.steps} at {self.rate:g} Hz ({'paced' if self.paced else 'as fast as possible'})",
            f"stop reason     {self.stop_reason}",
            f"overruns        {self.overruns} (skipped periods {self.skipped})",
            f"period error    p50 {f(self.period_error_p50)}  p99 {f(self.period_error_p99)}  max {f(self.period_error_max)}",
            f"jitter (std)    {f(self.jitter)}",
            f"compute         p50 {f(self.compute_p50)}  p99 {f(self.compute_p99)}  max {f(self.compute_max)}",
            f"controller      p50 {f(self.controller_p50)}  p99 {f(self.controller_p99)}  "
            f"({self.controller_share:.0%} of compute)",
        ]
        if self.position_error_max == self.position_error_max:
            lines.append(
                f"position error  max {self.position_error_max * 1e3:.4f} mm  rms {self.position_error_rms * 1e3:.4f} mm"
            )
        if self.log:
            lines.append(f"log             {self.log}")
        return "\n".join(lines)


class _Record:
    """Preallocated per-step arrays (one row per step)."""

    def __init__(self, steps: int, n: int, dof: int):
        self.steps = 0
        self.time = np.full(steps, np.nan)
        self.wake_error = np.full(steps, np.nan)
        self.compute = np.full(steps, np.nan)
        self.controller = np.full(steps, np.nan)
        self.overrun = np.zeros(steps, dtype=bool)
        self.angles = np.full((steps, n), np.nan)
        self.rates = np.full((steps, n), np.nan)
        self.tensions_measured = np.full((steps, n), np.nan)
        self.index = np.zeros(steps, dtype=np.int64)  # the reference sample of each step
        self.reference = np.full((steps, 3, dof), np.nan)
        self.estimate = np.full((steps, dof), np.nan)
        self.truth = np.full((steps, dof), np.nan)
        self.command = np.full((steps, 3, n), np.nan)  # values, feedforward, tensions
        self.flags = np.zeros((steps, 4), dtype=bool)  # feasible, saturated, fk_converged, safe_stop
        self.events: list[tuple[float, str, str]] = []

    def trim(self) -> dict:
        k = self.steps
        return {name: getattr(self, name)[:k] for name in (
            "time", "wake_error", "compute", "controller", "overrun", "angles", "rates", "tensions_measured",
            "reference", "estimate", "truth", "command", "flags")} | {"events": list(self.events)}


class LoopRunner:
    """Runs ``controller`` on ``hardware`` along ``reference`` at ``rate`` Hz.

    ``reference`` is a ``cdpr.Trajectory`` (or any object with ``time``, ``poses``, ``velocities``
    and ``accelerations``); it is resampled once to the loop's rate (linear interpolation of each
    array). ``log`` is an ``.mcap`` path. ``overrun`` is ``"warn"`` (count and go on), ``"skip"``
    (drop the missed periods and keep the schedule) or ``"stop"``; ``max_overruns`` stops the run
    past that many. ``watchdog`` (s) is the longest a step may stall before a separate thread puts
    the drives in their safe state (None: off). ``cpu`` pins the loop's thread to one core and
    ``priority`` asks for SCHED_FIFO at that priority; where the system refuses, a warning says so
    and the run goes on. ``spin`` (s) is how long before each deadline the loop stops sleeping and
    spins.
    """

    def __init__(self, hardware, controller, reference, *, rate: float = 1000.0, log: str | None = None,
                 max_overruns: int | None = None, overrun: str = "warn", watchdog: float | None = 0.5,
                 cpu: int | None = None, priority: int | None = None, spin: float = 5e-4):
        rate = float(rate)
        if not (math.isfinite(rate) and rate > 0):
            raise InvalidInputError(f"rate: must be finite and > 0, got {rate}")
        if overrun not in OVERRUN_POLICIES:
            raise InvalidInputError(f"overrun: must be one of {OVERRUN_POLICIES}, got {overrun!r}")
        if max_overruns is not None and (not isinstance(max_overruns, int) or max_overruns < 0):
            raise InvalidInputError(f"max_overruns: must be a whole number >= 0 or None, got {max_overruns!r}")
        if watchdog is not None and not (math.isfinite(float(watchdog)) and float(watchdog) > 0):
            raise InvalidInputError(f"watchdog: must be finite and > 0 or None, got {watchdog!r}")
        if not (math.isfinite(float(spin)) and 0 <= float(spin) < 1.0 / rate):
            raise InvalidInputError(f"spin: must be in [0, 1/rate), got {spin!r}")
        if log is not None and not str(log).lower().endswith(".mcap"):
            raise InvalidInputError(f"log: must be an .mcap path, got {log!r}")
        for name in ("read", "write", "deactivate", "activate"):
            if not callable(getattr(hardware, name, None)):
                raise InvalidInputError(f"hardware: has no {name}() (expected a cdpr.hardware.Hardware)")
        if not callable(getattr(controller, "step", None)):
            raise InvalidInputError("controller: has no step(measurement, reference, dt)")
        self.hardware = hardware
        self.controller = controller
        self.rate = rate
        self.log = None if log is None else str(log)
        self.max_overruns = max_overruns
        self.overrun = overrun
        self.watchdog = None if watchdog is None else float(watchdog)
        self.cpu = cpu
        self.priority = priority
        self.spin = float(spin)
        self._reference = _resample(reference, rate)
        dof = self._reference[0].shape[1]
        self._position_dim = Motion(_motion_of(reference, dof)).position_dim
        self.record: dict | None = None

    @property
    def reference_steps(self) -> int:
        return self._reference[0].shape[0]

    def run(self, duration: float | None = None) -> RunReport:
        """Runs for ``duration`` seconds (default: the whole reference) and returns the report."""
        poses, velocities, accelerations = self._reference
        steps = self.reference_steps
        if duration is not None:
            duration = float(duration)
            if not (math.isfinite(duration) and duration > 0):
                raise InvalidInputError(f"duration: must be finite and > 0, got {duration}")
            steps = min(steps, int(round(duration * self.rate)) + 1)
        hw, controller = self.hardware, self.controller
        n = hw.n_cables
        rec = _Record(steps, n, poses.shape[1])
        period = 1.0 / self.rate
        paced = bool(getattr(hw, "realtime", True))
        stop_reason = "completed"
        failure: BaseException | None = None
        overruns = skipped = 0
        beat = [_time.perf_counter(), False]  # last step start, loop finished
        watchdog_fired = threading.Event()
        restore = self._realtime_settings()
        gc_was_enabled = gc.isenabled()

        def watch():
            while not beat[1]:
                _time.sleep(self.watchdog / 4)
                if not beat[1] and _time.perf_counter() - beat[0] > self.watchdog:
                    watchdog_fired.set()
                    try:
                        hw.deactivate()
                    finally:
                        return

        watcher = threading.Thread(target=watch, name="cdpr-watchdog", daemon=True) if self.watchdog else None
        try:
            hw.activate()
            mode = getattr(controller, "drive", None)
            if mode is not None and mode != hw.mode:
                hw.set_mode(mode)
            if callable(getattr(controller, "reset", None)):
                controller.reset(poses[0])
            rec.events.append((0.0, "start", f"{steps} steps at {self.rate:g} Hz"))
            if watcher is not None:
                watcher.start()
            gc.disable()
            start = _time.perf_counter() + (period if paced else 0.0)  # the first deadline one period ahead
            beat[0] = start
            k = 0
            while k < steps:
                t = k * period
                deadline = start + t
                if paced:
                    now = _time.perf_counter()
                    if deadline - now > self.spin:
                        _time.sleep(deadline - now - self.spin)
                    while _time.perf_counter() < deadline:
                        pass
                woke = _time.perf_counter()
                beat[0] = woke
                if watchdog_fired.is_set():
                    stop_reason = "watchdog"
                    break
                m = hw.read(t, period)
                truth = hw.true_pose()
                ref = _core.Reference(poses[k], velocity=velocities[k], acceleration=accelerations[k])
                c0 = _time.perf_counter()
                command = controller.step(m, ref, period)
                c1 = _time.perf_counter()
                if watchdog_fired.is_set():
                    stop_reason = "watchdog"
                    break
                hw.write(t, period, command)
                done = _time.perf_counter()
                i = rec.steps
                rec.index[i] = k
                rec.time[i] = t
                rec.wake_error[i] = woke - deadline if paced else np.nan
                rec.compute[i] = done - woke
                rec.controller[i] = c1 - c0
                _store(rec, i, m, command, controller, truth)
                rec.steps += 1
                if command.safe_stop:
                    stop_reason = "controller safe stop"
                    rec.events.append((t, "safe_stop", "the controller commanded its safe stop"))
                    break
                k += 1
                if paced and done > start + k * period:
                    overruns += 1
                    rec.overrun[i] = True
                    if self.overrun == "stop" or (self.max_overruns is not None and overruns > self.max_overruns):
                        stop_reason = "overruns"
                        rec.events.append((t, "overrun", f"step {i} ended {done - start - k * period:.6f} s late"))
                        break
                    if self.overrun == "skip":
                        late = int((done - start) * self.rate) + 1 - k
                        skipped += late
                        k += late
        except KeyboardInterrupt:
            stop_reason = "interrupted"
            rec.events.append((rec.time[rec.steps - 1] if rec.steps else 0.0, "interrupted", "Ctrl-C"))
        except Exception as exc:  # the machine or the controller failed: safe state, log, re-raise
            if watchdog_fired.is_set():  # the watchdog deactivated the machine under a stalled step
                stop_reason = "watchdog"
            else:
                failure = exc
                stop_reason = f"error: {type(exc).__name__}: {exc}"
                rec.events.append((rec.time[rec.steps - 1] if rec.steps else 0.0, "error", stop_reason))
        finally:
            beat[1] = True
            if gc_was_enabled:
                gc.enable()
            restore()
            try:
                hw.deactivate()
            except Exception as exc:  # the safe stop itself failed: say so, in the log and the report
                rec.events.append((rec.time[rec.steps - 1] if rec.steps else 0.0, "error",
                                   f"deactivate failed: {type(exc).__name__}: {exc}"))
                if failure is None:
                    failure = exc
                    stop_reason = f"error: deactivate failed: {exc}"
        if watchdog_fired.is_set() and stop_reason == "completed":
            stop_reason = "watchdog"
        if stop_reason == "watchdog":
            rec.events.append((rec.time[rec.steps - 1] if rec.steps else 0.0, "watchdog",
                               f"a step stalled for more than {self.watchdog} s"))
        rows = rec.index[: rec.steps]
        rec.reference[: rec.steps] = np.stack([poses[rows], velocities[rows], accelerations[rows]], axis=1)
        self.record = rec.trim()
        report = self._report(rec, paced, overruns, skipped, stop_reason)
        if self.log is not None:
            from . import log as _log

            _log.write(self.log, self.record, _log_metadata(self, report))
        if failure is not None:
            failure.report = report
            raise failure
        return report

    def _report(self, rec, paced, overruns, skipped, stop_reason) -> RunReport:
        k = rec.steps
        wake = rec.wake_error[:k]
        compute = rec.compute[:k]
        ctrl = rec.controller[:k]

        def pct(x, q):
            return float(np.percentile(x, q)) if x.size and np.isfinite(x).all() else math.nan

        starts = rec.time[:k] + np.nan_to_num(wake) if paced else None
        jitter = float(np.std(np.diff(starts))) if paced and k > 2 else math.nan
        truth = rec.truth[:k, : self._position_dim]
        desired = rec.reference[:k, 0, : self._position_dim]
        if k and np.isfinite(truth).all():
            err = np.linalg.norm(truth - desired, axis=1)
            emax, erms = float(err.max()), float(np.sqrt(np.mean(err**2)))
        else:
            emax = erms = math.nan
        return RunReport(
            steps=k, rate=self.rate, paced=paced, overruns=overruns, skipped=skipped,
            period_error_p50=pct(wake, 50), period_error_p99=pct(wake, 99),
            period_error_max=float(wake.max()) if paced and k else math.nan,
            jitter=jitter,
            compute_p50=pct(compute, 50), compute_p99=pct(compute, 99),
            compute_max=float(compute.max()) if k else math.nan,
            controller_p50=pct(ctrl, 50), controller_p99=pct(ctrl, 99),
            controller_share=float(ctrl.sum() / compute.sum()) if k and compute.sum() > 0 else math.nan,
            position_error_max=emax, position_error_rms=erms, stop_reason=stop_reason, log=self.log,
        )

    def _realtime_settings(self):
        """Pins the thread and raises its priority where asked and permitted; returns the undo."""
        undo = []
        if self.cpu is not None:
            try:
                old = os.sched_getaffinity(0)
                os.sched_setaffinity(0, {int(self.cpu)})
                undo.append(lambda: os.sched_setaffinity(0, old))
            except (OSError, AttributeError, ValueError) as exc:
                warnings.warn(f"cpu={self.cpu}: could not pin the loop ({exc}); running unpinned", RuntimeWarning,
                              stacklevel=3)
        if self.priority is not None:
            try:
                old_policy, old_param = os.sched_getscheduler(0), os.sched_getparam(0)
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(self.priority)))
                undo.append(lambda: os.sched_setscheduler(0, old_policy, old_param))
            except (OSError, AttributeError, ValueError) as exc:
                warnings.warn(f"priority={self.priority}: SCHED_FIFO refused ({exc}); running at normal priority",
                              RuntimeWarning, stacklevel=3)

        def restore():
            for u in reversed(undo):
                try:
                    u()
                except OSError:
                    pass

        return restore


def _store(rec, i, m, command, controller, truth):
    rec.angles[i] = m.angles
    if m.rates is not None:
        rec.rates[i] = m.rates
    if m.tensions is not None:
        rec.tensions_measured[i] = m.tensions
    estimate = getattr(controller, "estimate", None)
    if estimate is not None:
        rec.estimate[i] = estimate
    if truth is not None:
        rec.truth[i] = truth
    rec.command[i, 0] = command.values
    rec.command[i, 1] = command.feedforward
    rec.command[i, 2] = command.tensions
    rec.flags[i] = (command.feasible, command.saturated, command.fk_converged, command.safe_stop)


def _motion_of(reference, dof: int) -> str:
    motion = getattr(reference, "motion", None)
    if motion is not None:
        return motion
    candidates = [m.name for m in Motion.all() if m.dof == dof]
    if len(candidates) != 1:
        raise InvalidInputError(f"reference: give a cdpr.Trajectory (its motion); {dof} coordinates could be "
                                f"{' or '.join(candidates)}")
    return candidates[0]


def _resample(reference, rate: float):
    try:
        t = np.asarray(reference.time, dtype=float)
        arrays = [np.asarray(getattr(reference, name), dtype=float) for name in ("poses", "velocities", "accelerations")]
    except AttributeError as exc:
        raise InvalidInputError(f"reference: expected a cdpr.Trajectory ({exc})") from None
    if t.ndim != 1 or t.size < 2 or not np.isfinite(t).all() or np.any(np.diff(t) <= 0):
        raise InvalidInputError("reference.time: must hold at least 2 finite, increasing times")
    for name, a in zip(("poses", "velocities", "accelerations"), arrays):
        if a.ndim != 2 or a.shape[0] != t.size or not np.isfinite(a).all():
            raise InvalidInputError(f"reference.{name}: must be a finite ({t.size}, dof) array")
    steps = int(math.floor((t[-1] - t[0]) * rate + 1e-9)) + 1
    grid = t[0] + np.arange(steps) / rate
    if steps == t.size and np.allclose(grid, t, rtol=0, atol=1e-12):
        return tuple(np.ascontiguousarray(a) for a in arrays)
    return tuple(
        np.ascontiguousarray(np.column_stack([np.interp(grid, t, a[:, j]) for j in range(a.shape[1])]))
        for a in arrays
    )


def _log_metadata(runner, report) -> dict[str, str]:
    hw = runner.hardware
    return {
        "rate": repr(runner.rate),
        "hardware": type(hw).__name__,
        "mode": str(getattr(hw, "mode", "")),
        "unit": _core.Command(hw.mode, np.zeros(hw.n_cables)).unit,  # the core's unit of the mode
        "controller": type(runner.controller).__name__,
        "stop_reason": report.stop_reason,
        "steps": str(report.steps),
        "n_cables": str(hw.n_cables),
        "position_dim": str(runner._position_dim),
    }

