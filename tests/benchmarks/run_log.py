"""What the benchmark scripts read from a `micromacro run` log (dense_n_scan.sh, lammps_n_scan.sh)."""
import re


def stepping_seconds(log):
    """The wall time of the run's steps and their count, without the checkpoint writes inside it.

    The log prints both the time and the rate; whichever has more digits is used (the rate at
    small N, the time at large N). The first checkpoint, of the initial state, is written before
    the clock starts; the others are inside the stepping time and are taken out.
    """
    m = re.search(r"(\d+) steps in ([\d.]+) s \((\d+) steps/s\)", log)
    if not m:
        raise ValueError("no `N steps in T s (R steps/s)` line in the run's log")
    steps, seconds, rate = int(m.group(1)), float(m.group(2)), int(m.group(3))
    if 0.5 / rate < 0.05 / max(seconds, 1e-9):
        seconds = steps / rate
    ck = re.search(r"(\d+) checkpoints, [\d.]+ MB each, ([\d.]+) ms per write", log)
    if ck:
        seconds -= (int(ck.group(1)) - 1) * float(ck.group(2)) / 1e3
    return seconds, steps


def _phases(log):
    """Each phase line of a run of more than one phase, as (steps, seconds, builds)."""
    return [(int(steps), float(seconds), int(builds)) for steps, seconds, builds in re.findall(
        r": phase \d+ \([^)]*\): (\d+) steps in ([\d.eE+-]+) s \(\d+ steps/s\), (\d+) neighbour builds", log)]


def timed_phase_seconds(log):
    """The wall time and steps of the run's last protocol phase, when the run printed its phases.

    A run of more than one phase prints one line per phase (`phase K (kind): S steps in T s`),
    each timed from its first step to the end of its last, without the checkpoint at its end.
    The N scans put an untimed warm-up phase first, so that every N is timed over the same steps
    of the protocol and without the run's cold start. A run of one phase: stepping_seconds.
    """
    phases = _phases(log)
    if not phases:
        return stepping_seconds(log)
    steps, seconds, _ = phases[-1]
    return seconds, steps


def timed_phase_builds(log):
    """The neighbour builds of the phase timed_phase_seconds times (of the whole run for one phase)."""
    phases = _phases(log)
    if phases:
        return phases[-1][2]
    return int(re.search(r"(\d+) neighbour builds", log).group(1))
