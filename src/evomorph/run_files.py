"""The layout of a run directory (what `evomorph evolve --out DIR` writes): the one place that
names its files, for the evolution loop, the CLI and the workflow's rules.

The four final outputs (written all or none, in `RunFiles.outputs` order) lie in the run
directory itself; the resumable state and its journals in ``state/``; the lock file that a
running `evomorph evolve` holds (kept afterwards) beside the outputs."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True, kw_only=True)
class RunFiles:
    """The files of the run directory ``root`` (paths below ``root``, whether or not they
    exist)."""

    root: Path

    @property
    def history(self) -> Path:
        """One row per member of each generation's population after selection (Parquet)."""
        return self.root / "history.parquet"

    @property
    def evaluations(self) -> Path:
        """One row per evaluation, i.e. per individual ever born (Parquet)."""
        return self.root / "evaluations.parquet"

    @property
    def final_population(self) -> Path:
        """The final generation, the run's identity, best robot and software (JSON)."""
        return self.root / "final_population.json"

    @property
    def best(self) -> Path:
        """The run's best robot as the plain robot JSON that `evomorph simulate` reads."""
        return self.root / "best.json"

    @property
    def outputs(self) -> tuple[Path, Path, Path, Path]:
        """The final outputs, in the order they are placed: all present = the run finished."""
        return (self.history, self.evaluations, self.final_population, self.best)

    @property
    def state_dir(self) -> Path:
        """The folder of the resumable state: delete it to restart the run from scratch."""
        return self.root / "state"

    @property
    def state(self) -> Path:
        """The state file, written atomically after every generation (not an output)."""
        return self.state_dir / "state.json"

    @property
    def history_journal(self) -> Path:
        """The journal of the history rows so far (JSON lines)."""
        return self.state_dir / "history.jsonl"

    @property
    def evaluations_journal(self) -> Path:
        """The journal of the evaluation rows so far (JSON lines)."""
        return self.state_dir / "evaluations.jsonl"

    @property
    def lock(self) -> Path:
        """The lock file of a running `evomorph evolve` (it holds the writer's PID)."""
        return self.root / ".evolve.lock"
