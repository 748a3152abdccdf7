"""The steady-state (mu + lambda) loop of docs/method.md §10: one condition, one seed, resumable.

Generation 0 is mu random individuals (minimal CPPNs + ``initial_mutations`` mutations for
body and brain). Each later generation makes lambda offspring — two distinct parents by
binary tournaments; body child = mutate(crossover(body1, body2)), brain likewise (or a copy
of parent 1's genomes before mutation when crossover is off) — evaluates them in one batch,
and keeps mu distinct survivors of the mu + lambda pool, each the winner of a binary
tournament over the whole pool (a winner chosen already is drawn anew, as the reference
does). Invalid individuals have fitness −inf. Nothing is re-evaluated.

Evaluation is deterministic, so an individual whose body and brain equal those of an earlier
individual of the run (the terrain and the simulation settings are the run's: its identity)
takes that individual's outcome (fitness, valid, reason) instead of being simulated again:
the evaluation cache (`EvolutionSettings.evaluation_cache`, on by default), keyed by a SHA-256
of the run's identity and the body and brain JSON that the evaluations journal records. It
lives in the run's state: a resumed run rebuilds it from the evaluations journal, from the
first individual that this software evaluated (a run resumed under other software, see
`evomorph.evolution.provenance`, simulates again what the earlier software simulated). The
records are byte-identical with the cache on and off; the number of known outcomes goes to the
log and to the state file (``evaluation_cache``), never into the records.

Two random streams, both derived from the condition and the seed (or the seed alone:
`EvolutionSettings.random_state`) and saved in the state file: one for neat-python (the
global `random` module, swapped in by `neat_random`), one for selection.

Files in the run directory (named by `evomorph.run_files.RunFiles`): ``state/state.json``
(atomic, after every generation), ``state/history.jsonl`` and ``state/evaluations.jsonl``
(journals), and at the end the final outputs ``history.parquet``, ``evaluations.parquet``,
``final_population.json``, ``best.json``, written all or none
(`evomorph.files.write_all_or_none`).
``final_population.json`` and the state record the software
(`evomorph.evolution.provenance.software`) of the process that wrote them and of every process
that worked on the run, in order (``software_history``); it is not part of the run's identity.

A run is finished when its state file holds the last generation and all four final outputs
are present. Running a finished run again changes nothing and takes no lock, so it works in
a read-only folder: the state file and the journals are checked (read only), and the result
comes from the state file. Any other run holds an exclusive lock on ``.evolve.lock`` in the
run directory from start to end, so a second process on the same directory fails at once; it
removes the temporaries of atomic writes that a killed run left behind, checks the state file
and the journals (their recorded SHA-256) before it computes anything, and removes final
outputs that do not belong to the state (a run that will compute more generations has none),
so that a set of four is always one finish's set.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import random
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from neat.genome import DefaultGenome

from evomorph.body.descriptors import COUNT_NAMES, DESCRIPTOR_NAMES, Description, describe
from evomorph.body.grid import place
from evomorph.body.tree import BodyNode, parse_body
from evomorph.brain.weights import CpgWeights
from evomorph.errors import InputError
from evomorph.evolution.provenance import Software, software
from evomorph.evolution.records import EVALUATIONS_SCHEMA, HISTORY_SCHEMA, Journal, write_parquet
from evomorph.evolution.selection import select_parents, select_survivors
from evomorph.evolution.settings import EvolutionSettings
from evomorph.evolution.state import (
    fingerprint,
    load_state,
    new_state_header,
    restart_hint,
    write_state,
)
from evomorph.files import (
    exclusive_lock,
    remove_file,
    remove_temporaries,
    remove_temporary_sets,
    write_all_or_none,
)
from evomorph.genome.body_cppn import body_space, develop_body
from evomorph.genome.brain_cppn import brain_space, develop_brain
from evomorph.genome.operators import CppnSpace, neat_random, state_from_json, state_to_json
from evomorph.robot import BEST_RULE, Robot, fittest
from evomorph.run_files import RunFiles
from evomorph.sim.diagnostics import COLUMNS as DIAGNOSTIC_COLUMNS
from evomorph.sim.diagnostics import NOT_RUN_ROW, Diagnostics

log = logging.getLogger("evomorph.evolve")


class Outcome(Protocol):
    """What an evaluation returns (`evomorph.sim.evaluator.EvaluationResult` fits): read-only."""

    @property
    def fitness(self) -> float: ...

    @property
    def valid(self) -> bool: ...

    @property
    def reason(self) -> str: ...


def diagnostic_row(outcome: Outcome) -> list[Any]:
    """The record's diagnostics columns of ``outcome``: those of an
    `evomorph.sim.evaluator.EvaluationResult` that ran (`evomorph.sim.diagnostics`), else
    empty (an evaluator without diagnostics, or a robot rejected before its episode)."""
    diagnostics = getattr(outcome, "diagnostics", None)
    if not isinstance(diagnostics, Diagnostics):
        return list(NOT_RUN_ROW)
    return diagnostics.row(str(getattr(outcome, "flagged", "")))


#: Evaluates a batch of (body, brain) pairs, results in input order.
BatchEvaluate = Callable[[Sequence[tuple[BodyNode, CpgWeights]]], Sequence[Outcome]]

#: An evaluation's outcome as the cache keeps it: fitness, valid, reason, diagnostics columns.
Known = tuple[float, bool, str, tuple[Any, ...]]


def _compact(data: Any) -> str:
    return json.dumps(data, separators=(",", ":"))


@dataclass(kw_only=True)
class Individual:
    """One robot: genomes, phenotype, lineage and evaluation outcome."""

    id: int
    generation: int
    parent1: int | None
    parent2: int | None
    body_genome: DefaultGenome
    brain_genome: DefaultGenome
    body: BodyNode
    brain: CpgWeights
    description: Description
    fitness: float = -math.inf
    valid: bool = False
    reason: str = ""
    #: the evaluation's diagnostics columns (`diagnostic_row`); in the records only
    diagnostics: list[Any] = field(default_factory=lambda: list(NOT_RUN_ROW), compare=False)
    _state_json: str | None = field(default=None, repr=False, compare=False)
    _robot_json: tuple[str, str] | None = field(default=None, repr=False, compare=False)

    def robot_json(self) -> tuple[str, str]:
        """(body JSON, brain JSON) as the evaluations journal records them, computed once."""
        if self._robot_json is None:
            self._robot_json = (_compact(self.body.to_dict()), _compact(self.brain.to_dict()))
        return self._robot_json

    def state_json(self) -> str:
        """`to_dict` as JSON, computed once (an individual does not change once evaluated)."""
        if self._state_json is None:
            self._state_json = json.dumps(self.to_dict(), allow_nan=True, separators=(",", ":"))
        return self._state_json

    def morphology(self) -> list[float | int]:
        d = self.description
        return [getattr(d, n) for n in DESCRIPTOR_NAMES] + [getattr(d, n) for n in COUNT_NAMES]

    def evaluation_row(self) -> list[Any]:
        return [
            self.id,
            self.generation,
            self.parent1,
            self.parent2,
            self.fitness,
            self.valid,
            self.reason,
            *self.morphology(),
            *self.robot_json(),
            *self.diagnostics,
        ]

    def history_row(self, generation: int) -> list[Any]:
        return [generation, self.id, self.parent1, self.parent2, self.fitness, *self.morphology()]

    def robot_dict(self) -> dict[str, Any]:
        """The robot JSON (`evomorph simulate`) with id and fitness metadata."""
        return {
            "body": self.body.to_dict(),
            "brain": self.brain.to_dict(),
            "id": self.id,
            "generation": self.generation,
            "fitness": self.fitness if math.isfinite(self.fitness) else None,
        }

    def to_dict(self, *, exact: bool = True) -> dict[str, Any]:
        """Everything, genomes included: for the state file (``exact``: fitness −inf kept)
        or for final_population.json (strict JSON: non-finite fitness as null)."""
        return {
            **self.robot_dict(),
            "fitness": self.fitness if exact or math.isfinite(self.fitness) else None,
            "parent1": self.parent1,
            "parent2": self.parent2,
            "valid": self.valid,
            "reason": self.reason,
            "description": self.description.to_dict(),
            "body_genome": CppnSpace.to_dict(self.body_genome),
            "brain_genome": CppnSpace.to_dict(self.brain_genome),
        }


@dataclass(kw_only=True)
class GenerationStats:
    """Timing and summary of one generation (seconds)."""

    generation: int
    evaluations: int
    #: Of those, outcomes known from an earlier individual of the run (not simulated).
    known: int
    wall_s: float
    evaluate_s: float
    best_fitness: float
    mean_fitness: float


@dataclass(kw_only=True)
class EvolutionResult:
    """What `evolve` returns: the run's best individual (`evomorph.robot.BEST_RULE`), the
    fittest ever evaluated, the final population and per-generation statistics of this
    invocation (a resumed run reports only the generations it ran)."""

    out_dir: Path
    best: Individual
    best_ever: Individual
    population: list[Individual]
    resumed_from: int | None
    generations: list[GenerationStats] = field(default_factory=list)
    #: Evaluations of the whole run (resumed or not) whose outcome the evaluation cache knew.
    known: int = 0


class _EvaluationCache:
    """The evaluation cache: the outcome of each body and brain the run evaluated, by `key`,
    for the individuals from id ``from_id`` on (those that this software evaluated);
    ``known``: the run's evaluations whose outcome it knew (not simulated)."""

    def __init__(self, identity: Mapping[str, Any]) -> None:
        self.outcomes: dict[bytes, Known] = {}
        self.from_id = 0
        self.known = 0
        self._prefix = fingerprint(identity).encode() + b"\n"

    def key(self, body_json: str, brain_json: str) -> bytes:
        """SHA-256 of the run's identity (terrain, simulation settings, ...) and the body and
        brain JSON."""
        text = f"{body_json}\n{brain_json}".encode()
        return hashlib.sha256(self._prefix + text).digest()

    def record(self, software: Software) -> dict[str, Any]:
        """What the state file records of the cache (``evaluation_cache``)."""
        return {"software": software, "from_id": self.from_id, "known": self.known}

    def restore(self, recorded: Any, software: Software) -> bool:
        """Take ``known`` and, if ``software`` filled the cache, ``from_id`` from the state's
        record; whether it did. `KeyError`, `TypeError` or `ValueError` if the record is
        corrupt."""
        self.known = int(recorded["known"])
        same = bool(recorded["software"] == software)
        if same:
            self.from_id = int(recorded["from_id"])
        return same

    def rebuild(self, rows: Iterable[Sequence[Any]]) -> None:
        """Add the outcomes of the evaluations journal's ``rows`` from id ``from_id`` on."""
        names = EVALUATIONS_SCHEMA.names
        at = [names.index(n) for n in ("id", "fitness", "valid", "reason", "body", "brain")]
        diagnostics = [names.index(name) for name, _ in DIAGNOSTIC_COLUMNS]
        for row in rows:
            key, fitness, valid, reason, body, brain = (row[i] for i in at)
            if key >= self.from_id:
                known = tuple(row[i] for i in diagnostics)
                self.outcomes[self.key(body, brain)] = (float(fitness), valid, reason, known)


def _hms(seconds: float) -> str:
    """h:mm:ss (hours not wrapped at 24)."""
    total = round(seconds)
    return f"{total // 3600}:{total % 3600 // 60:02d}:{total % 60:02d}"


class _Run:
    def __init__(
        self,
        settings: EvolutionSettings,
        evaluate: BatchEvaluate,
        out_dir: Path,
        identity: Mapping[str, Any],
    ) -> None:
        self.settings = settings
        self.evaluate = evaluate
        self.out_dir = out_dir
        self.files = RunFiles(root=out_dir)
        self.state_dir = self.files.state_dir
        self.state_path = self.files.state
        self.identity = json.loads(
            json.dumps({"evolution": settings.identity(), **identity}, allow_nan=True)
        )
        bugs = settings.cppn_bugs
        self.body_space = body_space(settings.modules, settings.operators, reference_bugs=bugs)
        self.brain_space = brain_space(settings.operators, reference_bugs=bugs)
        self.recovery = restart_hint(self.state_dir)
        self.history = Journal(self.files.history_journal, recovery=self.recovery)
        self.evaluations = Journal(self.files.evaluations_journal, recovery=self.recovery)
        self.neat_state = settings.random_state("neat")
        self.selection = random.Random()
        self.selection.setstate(settings.random_state("selection"))
        self.generation = -1
        self.next_id = 0
        self.population: list[Individual] = []
        #: The fittest individual ever evaluated (the first on a tie); the state file's "best".
        self.best_ever: Individual | None = None
        #: This process's software, and every distinct one that worked on this run (started
        #: it, resumed it, wrote its outputs), in order: recorded, never part of the identity.
        self.software = software()
        self.software_history: list[Software] = [self.software]
        self.cache = _EvaluationCache(self.identity)
        self._recorded_cache: Any = None

    # -- individuals ----------------------------------------------------------------------

    def _develop(
        self,
        key: int,
        generation: int,
        parents: tuple[int | None, int | None],
        body_genome: DefaultGenome,
        brain_genome: DefaultGenome,
    ) -> Individual:
        body = develop_body(self.body_space, body_genome, self.settings.modules)
        placed = place(body)
        brain = develop_brain(self.brain_space, brain_genome, placed)
        return Individual(
            id=key,
            generation=generation,
            parent1=parents[0],
            parent2=parents[1],
            body_genome=body_genome,
            brain_genome=brain_genome,
            body=body,
            brain=brain,
            description=describe(placed),
        )

    def _new_id(self) -> int:
        key = self.next_id
        self.next_id += 1
        return key

    def _initial(self) -> list[Individual]:
        m = self.settings.initial_mutations
        out = []
        with neat_random(self.neat_state) as after:
            for _ in range(self.settings.population_size):
                key = self._new_id()
                body = self.body_space.new_genome(key, m)
                brain = self.brain_space.new_genome(key, m)
                out.append(self._develop(key, 0, (None, None), body, brain))
        self.neat_state = after[0]
        return out

    def _offspring(self, generation: int) -> list[Individual]:
        pop = self.population
        fitness = [ind.fitness for ind in pop]
        self.body_space.start_generation()
        self.brain_space.start_generation()
        out = []
        with neat_random(self.neat_state) as after:
            for _ in range(self.settings.offspring_size):
                i, j = select_parents(fitness, self.selection)
                p1, p2 = pop[i], pop[j]
                key = self._new_id()
                genomes = []
                for space, g1, g2 in (
                    (self.body_space, p1.body_genome, p2.body_genome),
                    (self.brain_space, p1.brain_genome, p2.brain_genome),
                ):
                    if self.settings.crossover:
                        child = space.crossover(g1, p1.fitness, g2, p2.fitness, key)
                    else:
                        child = space.copy(g1, key)
                    space.mutate(child)
                    genomes.append(child)
                out.append(self._develop(key, generation, (p1.id, p2.id), *genomes))
        self.neat_state = after[0]
        return out

    def _evaluate(self, batch: list[Individual]) -> tuple[float, int]:
        """Evaluate ``batch``, each distinct (body, brain) not in the cache once: (seconds
        taken, outcomes the cache knew)."""
        start = time.perf_counter()
        use_cache = self.settings.evaluation_cache
        cache = self.cache.outcomes
        keys = [self.cache.key(*ind.robot_json()) for ind in batch] if use_cache else []
        first: dict[bytes, int] = {}  # key -> position in batch of its one simulation
        for i, key in enumerate(keys):
            if key not in cache and key not in first:
                first[key] = i
        todo = list(first.values()) if use_cache else list(range(len(batch)))
        results = self.evaluate([(batch[i].body, batch[i].brain) for i in todo]) if todo else []
        elapsed = time.perf_counter() - start
        if len(results) != len(todo):
            raise RuntimeError(f"the evaluator returned {len(results)} results for {len(todo)}")
        simulated: dict[int, Known] = {}
        for i, res in zip(todo, results, strict=True):
            f = float(res.fitness)
            valid = bool(res.valid) and not math.isnan(f)
            outcome = (f if valid else -math.inf, valid, str(res.reason or ""))
            simulated[i] = (*outcome, tuple(diagnostic_row(res)))
        for i, ind in enumerate(batch):
            if i in simulated:
                known_outcome = simulated[i]
                if use_cache:
                    cache[keys[i]] = known_outcome
            else:
                known_outcome = cache[keys[i]]
            ind.fitness, ind.valid, ind.reason, diagnostics = known_outcome
            ind.diagnostics = list(diagnostics)
            if not ind.valid:
                log.info("individual %d is invalid: %s", ind.id, ind.reason or "NaN fitness")
            if self.best_ever is None or ind.fitness > self.best_ever.fitness:
                self.best_ever = ind
        known = len(batch) - len(todo)
        self.cache.known += known
        return elapsed, known

    # -- state ----------------------------------------------------------------------------

    def _journal_records(self) -> dict[str, Any]:
        return {"history": self.history.record(), "evaluations": self.evaluations.record()}

    def _commit(self, born: list[Individual]) -> None:
        if self.generation == 0:
            # Generation −1 (started, nothing finished) before the journals get their first
            # rows: journals are never written without a state file.
            start = {**new_state_header(self.identity), "generation": -1}
            start["software"] = self.software_history
            start["journals"] = self._journal_records()
            write_state(self.state_path, json.dumps(start, allow_nan=True, separators=(",", ":")))
        self.evaluations.append(i.evaluation_row() for i in born)
        self.history.append(i.history_row(self.generation) for i in self.population)
        assert self.best_ever is not None
        head = {
            **new_state_header(self.identity),
            "generation": self.generation,
            "software": self.software_history,
            "next_id": self.next_id,
            "random": {
                "neat": state_to_json(self.neat_state),
                "selection": state_to_json(self.selection.getstate()),
            },
            "trackers": {
                "body": self.body_space.tracker_state(),
                "brain": self.brain_space.tracker_state(),
            },
            "journals": self._journal_records(),
            "evaluation_cache": self.cache.record(self.software),
        }
        text = json.dumps(head, allow_nan=True, separators=(",", ":"))
        population = ",".join(ind.state_json() for ind in self.population)
        write_state(
            self.state_path,
            f'{text[:-1]},"population":[{population}],"best":{self.best_ever.state_json()}}}',
        )

    def _individual_from(self, data: Mapping[str, Any]) -> Individual:
        key = int(data["id"])
        ind = Individual(
            id=key,
            generation=int(data["generation"]),
            parent1=data["parent1"],
            parent2=data["parent2"],
            body_genome=self.body_space.from_dict(data["body_genome"], key),
            brain_genome=self.brain_space.from_dict(data["brain_genome"], key),
            body=parse_body(data["body"]),
            brain=CpgWeights.from_dict(data["brain"]),
            description=Description(**data["description"]),
            fitness=float(data["fitness"]),
            valid=bool(data["valid"]),
            reason=str(data["reason"]),
        )
        return ind

    def _refuse_journals_without_state(self) -> None:
        for journal in (self.history, self.evaluations):
            if journal.path.is_file() and journal.path.stat().st_size > 0:
                raise InputError(
                    f"{self.state_path}: missing, but {journal.path} holds finished "
                    f"generations; restore the state file to resume, or {self.recovery}"
                )

    def resume(self) -> int | None:
        """Restore from the state file if there is one, after checking it and the journals
        (cut back to their recorded lengths); the generation it holds (−1: started, none
        finished), or None (no state file)."""
        if not self.state_path.exists():
            self._refuse_journals_without_state()
            self.history.start()
            self.evaluations.start()
            return None
        generation = self._restore()
        self.history.truncate()
        self.evaluations.truncate()
        if generation >= 0:  # the journals hold exactly what the state records: read them
            self._restore_cache(self._recorded_cache)
        return generation

    def _restore(self) -> int:
        """Restore from the existing state file after checking it and the journals, writing
        nothing; the generation it holds (−1: started, none finished)."""
        state = load_state(self.state_path, self.identity)
        journals = state["journals"]
        if not isinstance(journals, dict):
            raise InputError(f"{self.state_path}: the state file is corrupt; {self.recovery}")
        self.history.verify(journals.get("history"))
        self.evaluations.verify(journals.get("evaluations"))
        self._restore_software(state.get("software"))
        if state["generation"] == -1:
            return -1
        try:
            self.generation = int(state["generation"])
            self.next_id = int(state["next_id"])
            self.neat_state = state_from_json(state["random"]["neat"])
            self.selection.setstate(state_from_json(state["random"]["selection"]))
            self.body_space.restore_tracker(state["trackers"]["body"])
            self.brain_space.restore_tracker(state["trackers"]["brain"])
            self.population = [self._individual_from(d) for d in state["population"]]
            self.best_ever = self._individual_from(state["best"])
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise InputError(
                f"{self.state_path}: the state file is corrupt ({exc!r}); {self.recovery}"
            ) from None
        except InputError as exc:
            raise InputError(f"{self.state_path}: {exc}") from None
        if len(self.population) != self.settings.population_size:
            raise InputError(
                f"{self.state_path}: the population has the wrong size; {self.recovery}"
            )
        # the cache is rebuilt (`_restore_cache`) once the journals are cut back to their records
        self._recorded_cache = state.get("evaluation_cache")
        return self.generation

    def _restore_cache(self, recorded: Any) -> None:
        """The evaluation cache of the state's record (``None``: a state file from before
        the cache): rebuilt from the evaluations journal when the same software filled it,
        else started afresh at the next individual."""
        self.cache.from_id = self.next_id
        if recorded is None:
            return
        try:
            same = self.cache.restore(recorded, self.software)
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(
                f"{self.state_path}: the state file is corrupt ({exc!r}); {self.recovery}"
            ) from None
        if not same:
            log.info(
                "evaluation cache: the outcomes of individuals 0 ... %d were computed by other "
                "software; they are simulated again where they recur",
                self.next_id - 1,
            )
        elif self.settings.evaluation_cache:
            self.cache.rebuild(self.evaluations.rows())

    def _restore_software(self, recorded: Any) -> None:
        """The software history of the state (a state file from before it was recorded has
        none), with this process's software added if it is new to the run."""
        if not isinstance(recorded, list) or not all(isinstance(s, dict) for s in recorded):
            return
        history = list(recorded)
        if self.software not in history:
            history.append(self.software)
        self.software_history = history

    # -- outputs --------------------------------------------------------------------------

    def _outputs_complete(self) -> bool:
        return all(path.is_file() for path in self.files.outputs)

    def _remove_outputs(self) -> None:
        """Remove final outputs of an earlier run of this directory (this one is not finished,
        so they are not its own)."""
        for path in self.files.outputs:
            if remove_file(path):
                log.info("removed %s (an output of an earlier run)", path)

    def finished(self) -> EvolutionResult | None:
        """The result of this run if it has finished (`evolve`), found without writing
        anything; None if it has not, or if its state file or journals fail a check (the
        locked run reports that)."""
        if not self.state_path.is_file() or not self._outputs_complete():
            return None
        try:
            generation = self._restore()
        except InputError:
            return None
        if generation != self.settings.generations:
            return None
        log.info("%s: finished (generation %d); nothing to do", self.out_dir, generation)
        return self._result(resumed=generation, stats=[])

    def _result(self, *, resumed: int | None, stats: list[GenerationStats]) -> EvolutionResult:
        assert self.best_ever is not None
        return EvolutionResult(
            out_dir=self.out_dir,
            best=self.run_best(),
            best_ever=self.best_ever,
            population=list(self.population),
            resumed_from=resumed,
            generations=stats,
            known=self.cache.known,
        )

    def finish(self) -> None:
        """Write the final outputs, all or none."""
        assert self.best_ever is not None
        final = {
            "generation": self.generation,
            **self.identity,
            "software": self.software,
            "software_history": self.software_history,
            "individuals": [ind.to_dict(exact=False) for ind in self.population],
        }
        best = self.run_best()
        final["best_rule"] = BEST_RULE
        final["best"] = best.to_dict(exact=False)
        final["best_ever"] = self.best_ever.to_dict(exact=False)
        final_text = json.dumps(final, indent=1) + "\n"
        # best.json is the plain robot JSON that `evomorph simulate` reads.
        robot_text = json.dumps(Robot(best.body, best.brain).to_dict(), indent=1) + "\n"
        files = self.files
        writers = {
            files.history.name: lambda p: write_parquet(self.history.rows(), HISTORY_SCHEMA, p),
            files.evaluations.name: lambda p: write_parquet(
                self.evaluations.rows(), EVALUATIONS_SCHEMA, p
            ),
            files.final_population.name: lambda p: p.write_bytes(final_text.encode("utf-8")),
            files.best.name: lambda p: p.write_bytes(robot_text.encode("utf-8")),
        }
        assert tuple(writers) == tuple(path.name for path in files.outputs)
        write_all_or_none(files.root, writers)

    def run_best(self) -> Individual:
        """The run's best individual (`evomorph.robot.BEST_RULE`): the fittest of the current
        (at the end: the final) generation, the lowest id on a tie."""
        pop = self.population
        return pop[fittest([(ind.fitness, ind.id) for ind in pop])]

    # -- the loop -------------------------------------------------------------------------

    def _log(self, stats: GenerationStats, started: float, done: int) -> None:
        pop = self.population
        total = self.settings.generations
        sizes = [ind.description.size for ind in pop]
        las = [ind.description.linear_actuators for ind in pop]
        per_gen = (time.perf_counter() - started) / max(done, 1)
        eta = per_gen * (total - stats.generation)
        rate = stats.evaluations / stats.wall_s if stats.wall_s > 0 else math.inf
        log.info(
            "generation %d/%d: best %.4f mean %.4f | mean size %.2f | LA %d (%.2f per robot) | "
            "%.1f evaluations/s, %d of %d known | EA overhead %.1f%% | ETA %s",
            stats.generation,
            total,
            stats.best_fitness,
            stats.mean_fitness,
            sum(sizes) / len(sizes),
            sum(las),
            sum(las) / len(las),
            rate,
            stats.known,
            stats.evaluations,
            100.0 * (stats.wall_s - stats.evaluate_s) / stats.evaluate_s
            if stats.evaluate_s > 0
            else 0.0,
            _hms(eta),
        )

    def _stats(
        self, generation: int, n: int, known: int, wall: float, evaluate: float
    ) -> GenerationStats:
        finite = [i.fitness for i in self.population if math.isfinite(i.fitness)]
        return GenerationStats(
            generation=generation,
            evaluations=n,
            known=known,
            wall_s=wall,
            evaluate_s=evaluate,
            best_fitness=max(finite) if finite else -math.inf,
            mean_fitness=sum(finite) / len(finite) if finite else math.nan,
        )

    def _remove_leftovers(self) -> None:
        """Remove the temporaries of atomic writes (one file, or the output set) that a killed
        run left behind."""
        for output in (*self.files.outputs, self.files.state):
            for path in remove_temporaries(output):
                log.info("removed %s (a temporary file of a killed run)", path)
        for path in remove_temporary_sets(self.out_dir):
            log.info("removed %s (the temporary outputs of a killed run)", path)

    def _first_generation(self) -> GenerationStats:
        """Generation 0: the initial population, evaluated and committed."""
        t0 = time.perf_counter()
        born = self._initial()
        t_eval, known = self._evaluate(born)
        self.population = born
        self.generation = 0
        self._commit(born)
        return self._stats(0, len(born), known, time.perf_counter() - t0, t_eval)

    def _next_generation(self) -> GenerationStats:
        """One steady-state step: lambda offspring evaluated, mu survivors of the mu + lambda
        pool, committed."""
        t0 = time.perf_counter()
        generation = self.generation + 1
        born = self._offspring(generation)
        t_eval, known = self._evaluate(born)
        pool = self.population + born
        chosen = select_survivors(
            [ind.fitness for ind in pool], self.settings.population_size, self.selection
        )
        self.population = sorted((pool[i] for i in chosen), key=lambda ind: ind.id)
        self.generation = generation
        self._commit(born)
        wall = time.perf_counter() - t0
        return self._stats(generation, len(born), known, wall, t_eval)

    def run(self) -> EvolutionResult:
        self._remove_leftovers()
        resumed = self.resume()
        if resumed == self.settings.generations and self._outputs_complete():
            # Finished by another process since `evolve` looked.
            log.info("%s: finished (generation %d); nothing to do", self.out_dir, resumed)
            return self._result(resumed=resumed, stats=[])
        if self.generation < self.settings.generations:
            self._remove_outputs()
        if resumed == -1:
            log.info("resuming %s: no generation had finished, starting at 0", self.out_dir)
            resumed = None
        elif resumed is not None:
            log.info("resuming %s after generation %d", self.out_dir, resumed)
        stats: list[GenerationStats] = []
        started = time.perf_counter()
        if self.generation < 0:
            stats.append(self._first_generation())
            self._log(stats[-1], started, len(stats))
        while self.generation < self.settings.generations:
            stats.append(self._next_generation())
            self._log(stats[-1], started, len(stats))
        self.finish()
        self._log_cache()
        return self._result(resumed=resumed, stats=stats)

    def _log_cache(self) -> None:
        total = self.next_id
        state = "on" if self.settings.evaluation_cache else "off"
        log.info(
            "evaluation cache (%s): %d of the run's %d evaluations (%.1f%%) had a known outcome "
            "and were not simulated",
            state,
            self.cache.known,
            total,
            100.0 * self.cache.known / total if total else 0.0,
        )


def evolve(
    settings: EvolutionSettings,
    evaluate: BatchEvaluate,
    out_dir: str | Path,
    *,
    identity: Mapping[str, Any] | None = None,
) -> EvolutionResult:
    """Run (or resume, or finish) one evolution run into ``out_dir``; a finished run is
    left as it is (no lock, no write).

    ``evaluate`` scores a batch of (body, brain) pairs; ``identity`` is JSON-ready data
    that, with ``settings``, determines the results (condition, terrain, simulation
    settings); a state file of a run with another identity is refused.
    """
    out = Path(out_dir)
    done = _Run(settings, evaluate, out, identity or {}).finished()
    if done is not None:
        return done
    files = RunFiles(root=out)
    try:
        files.state_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the run directory: {exc.strerror}") from None
    with exclusive_lock(files.lock, holder="evomorph evolve"):
        return _Run(settings, evaluate, out, identity or {}).run()
