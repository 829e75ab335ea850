"""``hdrl reproduce --run --commit``: each finished trial's small results committed to git as the
sweep goes, so that a sweep of days, cut off at any point, leaves every finished trial in the
history (the issue: "commit results as trials finish").

One commit per trial, of its result folders only (``docs/results/reproduce/<experiment>/<trial_id>/``
of every experiment it served), with the message ``reproduce: <trial_id> (<experiments>)``.  The
commit names its paths (``git commit -- PATHS``), so whatever else is staged or changed in the
checkout stays as it is, and two sweeps on one checkout (the two lanes of a 2-core machine) may
commit at the same time: a commit that finds git's index locked by the other waits and tries again.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

from .plan import RESULTS_SUBDIR, results_dir

#: What ``hdrl reproduce`` (the report) writes, relative to the root: the page and its figures.
REPORT_PATH = Path("docs") / "REPRODUCTION.md"
FIGURES_GLOB = f"{RESULTS_SUBDIR.as_posix()}/*/*.png"

#: How long a commit waits, in all, for another process's git index lock (seconds).
LOCK_WAIT_S = 30.0


def _git(root: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=120)


def repository_problem(root: Path) -> str | None:
    """Why ``--commit`` cannot commit in ``root`` (None when it can): no git, not a work tree, or no
    committer identity."""
    if shutil.which("git") is None:
        return "--commit: git is not installed"
    top = _git(root, "rev-parse", "--show-toplevel")
    if top.returncode != 0:
        return f"--commit: {root} is not in a git work tree (git init, or run without --commit)"
    for key in ("user.name", "user.email"):
        if not _git(root, "config", key).stdout.strip():
            return f"--commit: git has no {key} in {root} (git config {key} ...)"
    return None


def commit_trial(root: Path, item: dict) -> str | None:
    """Commit the result folders of the work ``item`` (:func:`.plan.missing_work`) that exist; the
    new commit's hash, or None when there was nothing to commit.  A failure is printed and returns
    None: the results stay on disk, for the next commit or by hand."""
    tid = item["trial_id"]
    experiments = [e["experiment"] for e in item["evals"]]
    paths = [str(results_dir(root, e, tid).relative_to(root)) for e in experiments
             if results_dir(root, e, tid).is_dir()]
    if not paths:
        return None
    return commit_paths(root, paths, f"reproduce: {tid} ({', '.join(experiments)})", tid)


def commit_report(root: Path) -> str | None:
    """Commit the regenerated REPRODUCTION.md and the figures (new, changed and removed ones), after a
    ``--run --commit`` that wrote the report."""
    return commit_paths(root, [str(REPORT_PATH), f":(glob){FIGURES_GLOB}"],
                        "reproduce: REPRODUCTION.md regenerated", "REPRODUCTION.md")


def commit_paths(root: Path, paths: list[str], message: str, what: str) -> str | None:
    """``git add -A`` and commit exactly ``paths`` (git pathspecs, relative to ``root``); the new
    commit's hash, or None (nothing to commit, or a failure, printed)."""
    try:
        return _commit(root, paths, message, what)
    except (OSError, subprocess.SubprocessError) as exc:  # a git that hangs or vanished: the sweep goes on
        print(f"--commit: could not commit {what}: {exc}", file=sys.stderr, flush=True)
        return None


def _commit(root: Path, paths: list[str], message: str, tid: str) -> str | None:
    deadline = time.monotonic() + LOCK_WAIT_S
    while True:
        add = _git(root, "add", "-A", "--", *paths)
        out = add if add.returncode != 0 else _git(root, "commit", "-q", "-m", message, "--", *paths)
        if out.returncode == 0:
            return _git(root, "rev-parse", "HEAD").stdout.strip()
        text = (out.stderr + out.stdout).strip()
        if "nothing to commit" in text or "no changes added" in text:
            return None
        if "index.lock" in text and time.monotonic() < deadline:  # the other sweep is committing
            time.sleep(0.5)
            continue
        print(f"--commit: could not commit {tid}: {text.splitlines()[-1] if text else out.returncode}",
              file=sys.stderr, flush=True)
        return None
