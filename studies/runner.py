"""Plan and run a scene: tasks, executors, shards, atomic per-task files and the merged study store.

Planning (``plan``) turns a scene into tasks and decides what the scene does *not* need:

* isotropic variants (tripp = 1) solve no y-direction cell problems;
* a Stribeck curve on analytic factors runs no contact solve;
* a task whose file already exists (same content hash) is reused, never recomputed -- a factor table also
  when another scene in the same output folder computed it;
* ``realizations = "auto"``: two realizations first, then as many as their sampling error asks for
  (accuracy / 2, grown as (error / target)^2 up to ``max_realizations``), in rounds; the contact tolerance
  follows the accuracy too (``contact_tol_for``);
* loads whose predicted separation is so large that the asymptotes of docs/theory.md (§Asymptotes) meet the accuracy are not
  solved (the tables continue with those asymptotes);
* the grid and cell size come from the spectrum and the requested accuracy: ``ppw`` points per shortest
  wavelength (8 at accuracy 0.05, scaled as accuracy^-1/2 for a second-order discretisation), cells of
  ``cells`` roll-off wavelengths 2 pi / q0; a spectrum the grid cannot hold within ``max_grid`` is truncated
  at the grid's Nyquist wavenumber -- for both the numerical and the analytic tables of that variant, so
  that they compare on the same spectrum -- and the plan says so.

Tasks: one per (variant, realization) for numerical factor tables (a contact load path + cell problems:
seconds to minutes; with ``[factors] cell_check`` one more realization in a cell twice as long along the long
correlation direction, for the finite-cell error bars), one per variant for analytic tables and for Stribeck curves, one per (variant, supply) for
a rod seal (both strokes swept over the speeds, ``[rodseal]``; with both supplies the carried task continues from
the flooded task's stored strokes, a dependency its payload names in ``after``, and the macroscale tasks run in
rounds, each once what it reads exists; on analytic factors both read the variant's analytic table task), and for a
multiscale table one per (variant, realization, band), finest first, each reading the finer band's file (the factor
tasks run in rounds too).  Which tasks a factor source needs, how its
table is built and merged is the source's own (:mod:`studies.sources`); the macroscale kinds are
:data:`MACRO_TASKS`.  Each task writes its own
HDF5 file ``OUT/tasks/<scene>/<task>-<content hash>.h5`` by write-then-rename, so workers never share a file and a
killed run loses at most the tasks in flight.  The merge writes ``OUT/<scene>.h5`` (also atomically) from
the task files alone; re-running after a kill, or after the last shard, resumes and merges.

Executors: anything with ``submit(fn, *args) -> future`` -- ``concurrent.futures.ProcessPoolExecutor``
(the default, ``local``), a ``dask.distributed.Client`` (``dask [ADDRESS]``), or in-process (``serial``).
``shard=(i, n)`` runs every n-th pending task starting at i (SLURM job arrays), in a fixed order.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from homog.io import atomic_h5, provenance
from meanfield.adaptive import SCHEME_VERSION as ADAPTIVE_SCHEME

from .scene import Scene
from .sources import SOURCES, VariantPlan, load_topography
from .sources import contact_tol_for, grid_for, merge_tables  # noqa: F401  (public here before studies.sources)

__all__ = ["Task", "Plan", "StudyError", "plan", "run", "execute", "grid_for", "merge", "make_executor"]


class StudyError(RuntimeError):
    """Some tasks of a study failed; ``failed`` lists (task id, exception).  Finished tasks stay on disk."""

    def __init__(self, message, *, failed):
        self.failed = list(failed)
        super().__init__(message)

# cost model of a Stribeck task: ~0.7 s per speed at 201 nodes (this machine, one core)
_SECONDS_PER_SPEED_201 = 0.7


@dataclass
class Task:
    id: str
    kind: str          # a factor source's name (studies.sources.SOURCES) or a macroscale kind (MACRO_TASKS)
    variant: str
    payload: dict      # everything the worker needs (plain data: picklable, hashable as JSON)
    cost: float        # estimated seconds
    path: Path
    done: bool = False

    @property
    def key(self) -> str:
        """The content hash of the payload.  A payload that names what it reads by content (``finer``: the key of
        the multiscale band it continues) is hashed without the ids of those tasks (``needs``, where the runner
        finds their files), so variants that share a spectrum share the whole band chain."""
        pay = {k: v for k, v in self.payload.items() if k != "needs"} if "finer" in self.payload else self.payload
        return hashlib.sha256(json.dumps(pay, sort_keys=True, default=str).encode()).hexdigest()[:12]


@dataclass
class Plan:
    scene: Scene
    out: Path
    tasks: list
    notes: list
    unsettled: list = field(default_factory=list)  # variants whose realization count may still grow (auto)

    @property
    def pending(self):
        return [t for t in self.tasks if not t.done]

    def describe(self) -> str:
        lines = [f"scene {self.scene.name!r} (hash {self.scene.hash}) -> {self.out / (self.scene.name + '.h5')}"]
        lines += [f"  note: {n}" for n in self.notes]
        by = {}
        for t in self.tasks:
            by.setdefault(t.kind, []).append(t)
        for kind, ts in by.items():
            todo = list({t.path: t for t in ts if not t.done}.values())  # tasks sharing a file run once
            lines.append(f"  {kind:10s} {len(ts):4d} tasks, {len(ts) - len(todo):4d} reused, {len(todo):4d} to run, "
                         f"~{sum(t.cost for t in todo):.0f} s")
        pending = list({t.path: t for t in self.pending}.values())
        lines.append(f"  total: {len(pending)} tasks to run, estimated {sum(t.cost for t in pending):.0f} s of one "
                     "core")
        return "\n".join(lines)


def _task_dir(scene, out):
    # one folder per scene name; a task's own content hash decides reuse, so editing the Stribeck speeds
    # of a scene does not recompute its factor tables
    return Path(out) / "tasks" / scene.name


def _task_factory(tdir, variant):
    def task(*, id, kind, payload, cost):
        t = Task(id=id, kind=kind, variant=variant, payload=payload, cost=cost, path=Path())
        t.path = _task_path(tdir, t)
        return t
    return task


def plan(scene: Scene, out) -> Plan:
    """The tasks of a scene, which of them are already done, and what was skipped.

    Every factor source of the scene plans its own tasks (:class:`studies.sources.SourceKind`), on the smallest
    wavenumber any of them can hold; then the macroscale tasks (:data:`MACRO_TASKS`) that read them."""
    out = Path(out)
    tdir = _task_dir(scene, out)
    tasks, notes, unsettled = [], [], []
    f = scene.factors
    if scene.topography is not None:
        return _plan_topography(scene, out, tdir)
    for v in scene.variants:
        psd = scene.psd_of(v)  # None: smooth surfaces (a rod seal without [psd])
        kinds = [SOURCES[name] for name in (f.sources if f is not None else ())]
        q1 = None if psd is None else min([psd.q1] + [k.q1_limit(scene, psd) for k in kinds])
        vp = VariantPlan(scene=scene, variant=v, psd=psd, q1=q1, notes=notes, unsettled=unsettled,
                         task=_task_factory(tdir, v))
        for k in kinds:
            tasks.extend(k.plan(vp))
        tasks.extend(_macro_tasks(scene, vp, tasks))
    return _finish(scene, out, tdir, tasks, sorted(set(notes)), unsettled=unsettled)


def _macro_tasks(scene, vp, tasks) -> list:
    """The macroscale tasks of one variant (a Stribeck curve, a rod seal), each on the factor source its scene
    names (none: smooth surfaces)."""
    out = []
    for kind in MACRO_TASKS.values():
        spec = kind.spec(scene)
        if spec is None:
            continue
        inputs = dict(q1=None) if spec.factors is None else SOURCES[spec.factors].macro_inputs(
            vp, tasks, kind.label, shared=kind.shares_tables)
        if inputs is None:  # the source cannot be read yet (realizations still growing)
            continue
        out.extend(kind.plan(scene, vp, inputs))
    return out


def _stribeck_tasks(scene, vp, inputs) -> list:
    """The Stribeck curve of a variant on its factor source (``inputs``: that source's ``macro_inputs``)."""
    s = scene.stribeck
    payload = dict(kind="stribeck", psd=None if vp.psd is None else vp.psd.parameters(), q1=inputs["q1"],
                   E_r=scene.E_r, factors=s.factors, **s.for_variant(vp.variant),
                   speeds=s.speeds.values().tolist(), nodes=s.nodes, case=s.case,
                   # the rim's physics is part of what a curve is (None: LineContact's physical default)
                   regularisation=s.regularisation, rim_stress=s.rim_stress, boundary_film=s.boundary_film)
    if s.profiles:  # only when asked: the hash (and reuse) of curves without profiles stays as it was
        payload["profiles"] = True
    if s.accuracy is not None:  # likewise: adaptive meshes per speed instead of the fixed ``nodes``
        payload["accuracy"] = s.accuracy
        # the scheme's version is part of the curve: a curve stored by an earlier scheme is recomputed, not reused
        payload["adaptive_scheme"] = ADAPTIVE_SCHEME
        del payload["nodes"]
    payload.update({k: x for k, x in inputs.items() if k != "q1"})
    cost = s.speeds.n * (_SECONDS_PER_SPEED_201 * s.nodes / 201 if s.accuracy is None else 0.1)
    return [vp.task(id=f"stribeck/{vp.variant}", kind="stribeck", payload=payload, cost=cost)]


def _rodseal_tasks(scene, vp, inputs) -> list:
    """The rod seal of a variant: one task per supply, each a sweep of both strokes over the speeds (by
    continuation; "carried": the starved in-strokes from the fastest speed down) with its slow-return cycles."""
    s = scene.rodseal
    base = dict(kind="rodseal", psd=None if vp.psd is None else vp.psd.parameters(), q1=inputs["q1"], E_r=scene.E_r,
                factors=s.factors, r_oil=s.r_oil, r_air=s.r_air, load=s.load, eta=s.eta,
                stroke_length=s.stroke_length, speeds=s.speeds.values().tolist(), nodes=s.nodes,
                slow_return=s.slow_return, tau1=s.tau1, case=s.case)
    if s.factors is not None:  # a rough rod: the rim's physics is part of the result (the default since issue 21)
        base["regularisation"] = "shear-continuity"
    base.update({k: x for k, x in inputs.items() if k != "q1"})
    # measured on the study's lip (301 nodes, one core): 0.92 s per speed for both flooded strokes, 0.8 s more per
    # starved in-stroke
    per_speed = s.speeds.n * s.nodes / 301
    if s.supplies != ("flooded", "carried") and s.supplies != ("carried", "flooded"):
        return [vp.task(id=f"rodseal/{vp.variant}/{sup}", kind="rodseal", payload=dict(base, supply=sup),
                        cost=per_speed * (0.92 + (0.8 if sup == "carried" else 0.0))) for sup in s.supplies]
    # both supplies: the flooded task stores its solved strokes and the carried task continues from them (the
    # starved in-strokes only) instead of solving the same flooded sweep again; ``after`` is the dependency (the
    # runner starts it once the flooded file exists) and ``after_keys`` keys it by the flooded task's content
    flooded = vp.task(id=f"rodseal/{vp.variant}/flooded", kind="rodseal",
                      payload=dict(base, supply="flooded", store_strokes=True), cost=per_speed * 0.92)
    carried = vp.task(id=f"rodseal/{vp.variant}/carried", kind="rodseal",
                      payload=dict(base, supply="carried", after=[flooded.id], after_keys=[flooded.key]),
                      cost=per_speed * 0.8)
    return [{"flooded": flooded, "carried": carried}[sup] for sup in s.supplies]


def _task_path(tdir, t) -> Path:
    """The task's file: in this scene's folder, or -- for factor tables -- the file of the same content hash
    that another scene of the same output folder already computed (a cached table is reused, not recomputed)."""
    own = tdir / (t.id.replace("/", "__") + f"-{t.key}.h5")
    if own.exists() or t.kind not in SOURCES:
        return own
    return next(iter(sorted(tdir.parent.glob(f"*/*-{t.key}.h5"))), own)


def _finish(scene, out, tdir, tasks, notes, unsettled=()) -> Plan:
    """File names from the tasks' content hashes; a task whose file exists is done (reused)."""
    first, shared = {}, 0
    for t in tasks:
        t.path = _task_path(tdir, t)
        if t.kind in SOURCES:
            # factor tasks of the same content (variants that share a spectrum, or a multiscale band they share)
            # are one file: the first of them computes it, the others read it
            prim = first.setdefault((t.kind, t.key), t)
            if prim is not t:
                t.path = prim.path
                shared += 1
        t.done = t.path.exists()
        if t.done and t.path.parent != tdir:
            notes.append(f"{t.id}: the same table exists in scene {t.path.parent.name!r} -> reused")
    if shared:
        notes.append(f"{shared} factor task(s) have the same content as another of this scene -> computed once")
    return Plan(scene=scene, out=Path(out), tasks=tasks, notes=notes, unsettled=list(unsettled))


def _plan_topography(scene, out, tdir) -> Plan:
    """One measured map: each source's task over the loads (its own grid and size), then the optional Stribeck."""
    f = scene.factors
    surf = load_topography(scene.topography["file"])
    n = surf.heights.shape
    notes = [f"measured map {scene.topography['file']} ({n[0]} x {n[1]}, {surf.size[0]:.3g} x {surf.size[1]:.3g} m, "
             f"h_rms {surf.hrms():.3g} m, rms slope {surf.rms_slope():.3g}): its own grid, one 'realization'"]
    vp = VariantPlan(scene=scene, variant="measured", psd=None, q1=None, notes=notes, unsettled=[],
                     task=_task_factory(tdir, "measured"), surface=surf, topography=scene.topography)
    tasks = []
    for name in (f.sources if f is not None else ()):
        tasks.extend(SOURCES[name].plan_map(vp))
    tasks.extend(_macro_tasks(scene, vp, tasks))
    return _finish(scene, out, tdir, tasks, notes)


# ---------------------------------------------------------------------- the worker side
def _psd(payload):
    from homog import SelfAffinePSD

    p = SelfAffinePSD(**payload["psd"])
    return p.truncated(q1=payload["q1"]) if payload["q1"] < p.q1 else p


def _stribeck_curve(payload, source):
    """The Stribeck curve of a task on ``source`` (a FactorSource): fixed mesh, or adaptive to ``accuracy``."""
    from meanfield.linecontact import LineContact

    kw = dict(radius=payload["radius"], load=payload["load"], E_r=payload["E_r"], eta=payload["eta"],
              tau1=payload["tau1"], factors=source, case=payload["case"],
              regularisation=payload["regularisation"], rim_stress=payload["rim_stress"],
              boundary_film=payload["boundary_film"])
    if "accuracy" in payload:
        from meanfield.adaptive import adaptive_stribeck

        return adaptive_stribeck(np.array(payload["speeds"]), tol=payload["accuracy"], **kw)
    return LineContact(nodes=payload["nodes"], **kw).stribeck(np.array(payload["speeds"]))


def _run_stribeck(payload, source, f, after=None):
    curve = _stribeck_curve(payload, source)
    curve.to_hdf5(f.create_group("stribeck"), profiles=bool(payload.get("profiles")))


def _run_rodseal(payload, source, f, after=None):
    from meanfield.rodseal import LipProfile, RodSeal, read_strokes, write_strokes

    seal = RodSeal(lip=LipProfile(r_oil=payload["r_oil"], r_air=payload["r_air"]), load=payload["load"],
                   E_r=payload["E_r"], eta=payload["eta"], stroke_length=payload["stroke_length"],
                   supply=payload["supply"], nodes=payload["nodes"], factors=source, tau1=payload["tau1"],
                   case=payload["case"], **({"regularisation": payload["regularisation"]}
                                            if "regularisation" in payload else {}))
    flooded = None
    if payload.get("after"):  # the flooded task's strokes of the same seal and speeds: not solved again
        with h5py.File(after[payload["after"][0]], "r") as src:
            flooded = read_strokes(src["strokes"])
    sweep = seal.sweep(np.array(payload["speeds"]), flooded=flooded)
    if payload.get("store_strokes"):  # beside the "rodseal" group: the store (the merge copies that) stays as it was
        write_strokes(f.create_group("strokes"), sweep)
    g = f.create_group("rodseal")
    sweep.to_hdf5(g.create_group("sweep"))
    # the slow return: the out-stroke at speeds[i] with the (flooded, or under "carried" the re-solved) in-stroke
    # at speeds[i - slow_return]
    k, res = payload["slow_return"], sweep.results
    slow = [seal.cycle(res[i].out, res[i - k].in_flooded) for i in range(k, len(res))] if k else []
    gs = g.create_group("slow_return")
    gs.attrs["description"] = f"out-stroke at speeds[i], in-stroke at speeds[i - {k}]"
    for name, unit in (("v_out", "m/s"), ("v_in", "m/s"), ("leakage", "m^3/m"), ("friction_in", "N/m"),
                       ("h_back", "m"), ("starved", None)):
        d = gs.create_dataset(name, data=np.array([getattr(c, name) for c in slow], dtype=bool if unit is None
                                                  else float))
        if unit is not None:
            d.attrs["units"] = unit


@dataclass(frozen=True)
class MacroKind:
    """A macroscale kind of task: ``spec(scene)`` its table of the scene (None: none planned), ``plan(scene,
    variant plan, inputs) -> [Task]`` (``inputs`` from the factor source its spec names, ``spec.factors``, a key
    of studies.sources.SOURCES, or None for smooth surfaces), ``run(payload, factor source or None, open task
    file, after=)`` writes the group named after the kind (``after``: the paths of the macroscale tasks its
    payload's ``after`` lists, which it continues from), ``where(task)`` is its path under the variant's group of
    the store, ``label`` names it in the plan's notes, and ``shares_tables`` says its tasks of a variant read the
    variant's planned table tasks (several tasks, one table)."""

    spec: object
    plan: object
    run: object
    where: object
    label: str
    shares_tables: bool = False  # several tasks per variant: they read the variant's table tasks (macro_inputs)


MACRO_TASKS = {
    "stribeck": MacroKind(spec=lambda scene: scene.stribeck, plan=_stribeck_tasks, run=_run_stribeck,
                          where=lambda t: ("stribeck",), label="Stribeck"),
    "rodseal": MacroKind(spec=lambda scene: scene.rodseal, plan=_rodseal_tasks, run=_run_rodseal,
                         where=lambda t: ("rodseal", t.payload["supply"]), label="rod seal", shares_tables=True),
}
# the payload kinds of factor tasks -> their source kind
_FACTOR_TASK_KINDS = {k: s for s in SOURCES.values() for k in s.task_kinds}


def execute(payload: dict, path: str, needs: dict | None = None) -> str:
    """Run one task and write its file atomically; returns the path.  Top level, so any executor can ship it."""
    from homog.sources import FactorSource

    t0 = time.perf_counter()
    kind = payload["kind"]
    if kind not in _FACTOR_TASK_KINDS and kind not in MACRO_TASKS:
        raise ValueError(f"task kind = {kind!r}: must be one of {sorted(_FACTOR_TASK_KINDS) + sorted(MACRO_TASKS)}")
    psd = _psd(payload) if payload.get("psd") is not None else None
    if psd is None and "file" in payload and kind != "topography":
        from homog import TabulatedPSD

        psd = TabulatedPSD.from_surface(load_topography(payload["file"]))  # a measured map's own spectrum
    with atomic_h5(path) as f:
        f.attrs["task"] = json.dumps(payload, default=str)
        if kind in _FACTOR_TASK_KINDS:
            # ``needs``: the factor tasks it reads (a multiscale band: the finer band's file)
            reads = {i: pth for i, pth in (needs or {}).items() if i in payload.get("needs", ())} or None
            _FACTOR_TASK_KINDS[kind].build(payload, psd, reads).to_hdf5(f.create_group("factors"))
        else:
            # ``needs``: the factor tasks it reads (the source's), and the macroscale tasks it continues from
            # (``after``: a rod seal's carried supply on its flooded one)
            after = {i: pth for i, pth in (needs or {}).items() if i in payload.get("after", ())}
            tables = {i: pth for i, pth in (needs or {}).items() if i in payload.get("needs", ())}
            source = None
            if payload.get("factors") is not None:
                source = SOURCES[payload["factors"]].macro_source(payload, psd, tables if "needs" in payload else None)
                if not isinstance(source, FactorSource):
                    raise TypeError(f"the {payload['factors']!r} source built a {type(source).__name__}, which does "
                                    "not implement homog.sources.FactorSource")
            MACRO_TASKS[kind].run(payload, source, f, after=after)
        f.attrs["seconds"] = time.perf_counter() - t0
    return str(path)


# ---------------------------------------------------------------------- driver
class _Serial:
    """In-process executor (no pickling; used for debugging and the kill/resume test)."""

    class _Done:
        # a failed task raises from result(), as a pool's future does: the runner records it and goes on with the
        # other tasks (raised from submit, one failure ended the whole serial run and lost the tasks after it)
        def __init__(self, fn, args):
            self._v, self._e = None, None
            try:
                self._v = fn(*args)
            except Exception as e:  # noqa: BLE001 -- handed to the caller by result()
                self._e = e

        def result(self):
            if self._e is not None:
                raise self._e
            return self._v

    def submit(self, fn, *args):
        return self._Done(fn, args)


@contextlib.contextmanager
def make_executor(kind="local", *, address=None, workers=None):
    """``serial`` | ``local`` (process pool) | ``dask`` (``address`` of a scheduler, or a LocalCluster)."""
    if kind == "serial":
        yield _Serial()
    elif kind == "local":
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        # spawn: workers start clean (no inherited FFTW plans or numba state from the driver)
        with ProcessPoolExecutor(max_workers=workers or min(2, os.cpu_count() or 1),
                                 mp_context=mp.get_context("spawn")) as ex:
            yield ex
    elif kind == "dask":
        from dask.distributed import Client, LocalCluster

        if address:
            with Client(address) as c:
                yield c
        else:
            with LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cl, Client(cl) as c:
                yield c
    else:
        raise ValueError(f"executor = {kind!r}; allowed: 'serial', 'local', 'dask'")


def _progress(total, disable):
    try:
        from tqdm import tqdm

        return tqdm(total=total, unit="task", disable=disable, file=sys.stderr)
    except ImportError:  # progress is a nicety; the log lines carry the same information
        return contextlib.nullcontext(type("P", (), {"update": lambda self, n=1: None})())


def run(scene: Scene, out, *, executor=None, shard=None, log=print, progress=None) -> Path | None:
    """Run the pending tasks (of one shard, if given), then merge when every task is done.

    Returns the store path, or None when a shard finished but other shards' tasks are still missing."""
    p = plan(scene, out)
    log(p.describe())

    def pending_of(p):
        if shard is None:
            return p.pending
        return [t for k, t in enumerate(p.tasks) if k % shard[1] == shard[0] and not t.done]

    if shard is not None:
        i, n = shard
        if not (isinstance(i, int) and isinstance(n, int) and 0 <= i < n):
            raise ValueError(f"shard = {shard!r}; allowed: (i, n) with 0 <= i < n")
        log(f"shard {i}/{n}: {len(pending_of(p))} tasks")
    disable = progress is False or (progress is None and not sys.stderr.isatty())
    ctx = make_executor("local") if executor is None else contextlib.nullcontext(executor)
    failed = []

    def run_stage(ex, bar, stage):
        futs, paths = [], set()
        for t in stage:
            if t.path in paths:  # the same content as a task already submitted (_finish): one file, computed once
                continue
            needs = None
            if "needs" in t.payload or "after" in t.payload:
                deps = {d: next(x for x in p.tasks if x.id == d)
                        for d in list(t.payload.get("needs", ())) + list(t.payload.get("after", ()))}
                if not all(x.path.exists() for x in deps.values()):
                    log(f"skip {t.id}: waits for {[d for d, x in deps.items() if not x.path.exists()]}")
                    continue
                needs = {d: str(x.path) for d, x in deps.items()}
            t.path.parent.mkdir(parents=True, exist_ok=True)
            paths.add(t.path)
            futs.append((t, ex.submit(execute, t.payload, str(t.path), needs)))
        for t, fu in futs:
            try:
                fu.result()
            except Exception as e:  # one failed task must not lose the others: report, go on, fail at the end
                failed.append((t.id, e))
                log(f"FAILED {t.id}: {type(e).__name__}: {e}")
                bar.update(1)
                continue
            t.done = True
            with h5py.File(t.path, "r") as f:
                secs = float(f.attrs["seconds"])
            log(f"done {t.id} ({secs:.1f} s) -> {t.path.name}")
            bar.update(1)

    def run_rounds(ex, bar, stage):
        """``stage`` in rounds: the tasks whose inputs exist, then those that waited for them; what still waits
        (or everything left after a failure) is logged by the last call."""
        while stage and not failed:
            now = [t for t in stage if _ready(p, t)]
            if not now:
                break
            run_stage(ex, bar, now)
            stage = [t for t in stage if t not in now]
        run_stage(ex, bar, stage)

    with ctx as ex, _progress(len(pending_of(p)), disable) as bar:
        while True:  # factor tables; with realizations = "auto", in rounds planned from the finished ones
            stage1 = [t for t in pending_of(p) if t.kind in SOURCES]
            # factor tasks that read others (a multiscale band reads the finer band's file) in rounds
            run_rounds(ex, bar, stage1)
            if failed or not p.unsettled or not stage1:
                break
            p = plan(scene, out)
            log("next round:\n" + p.describe())
            if hasattr(bar, "total") and bar.total is not None:
                bar.total += len([t for t in pending_of(p) if t.kind in SOURCES])
        # the macroscale tasks, in rounds (a rod seal's carried supply continues from its flooded task's strokes)
        run_rounds(ex, bar, [t for t in pending_of(p) if t.kind not in SOURCES])
    if failed:
        raise StudyError(f"{len(failed)} task(s) failed: " + "; ".join(f"{i}: {type(e).__name__}: {e}" for i, e in failed)
                         + " (finished tasks are kept; fix and re-run to resume)", failed=failed)
    missing = [t.id for t in p.tasks if not t.path.exists()]
    if missing:
        log(f"{len(missing)} task(s) not done yet (other shards?): store not written; re-run to merge")
        return None
    return merge(p)


def _ready(p: Plan, t: Task) -> bool:
    """Whether every task ``t`` reads (its factor tables, ``needs``, and the tasks it continues from, ``after``) has
    its file."""
    deps = list(t.payload.get("needs", ())) + list(t.payload.get("after", ()))
    return all(x.path.exists() for x in p.tasks if x.id in deps)


def merge(p: Plan) -> Path:
    """Write the study store from the finished task files (atomically)."""
    scene = p.scene
    store = p.out / f"{scene.name}.h5"
    with atomic_h5(store) as f:
        f.attrs["study"] = scene.name
        f.attrs["scene_hash"] = scene.hash
        f.attrs["scene"] = json.dumps(scene.as_dict(), default=str)
        f.attrs["scene_toml"] = scene.source
        f.attrs["provenance"] = json.dumps(provenance())
        f.attrs["seed"] = scene.seed
        for v in scene.variants:
            g = f.create_group(v)
            if scene.topography is not None:
                g.attrs["topography"] = json.dumps(scene.topography)
            elif scene.psd:
                g.attrs["psd"] = json.dumps(scene.psd_of(v).parameters())
            for name, kind in SOURCES.items():  # each source's tasks of the variant, its own way
                kind.merge([t for t in p.tasks if t.variant == v and t.kind == name], g, scene)
            for t in p.tasks:
                if t.variant == v and t.kind in MACRO_TASKS:
                    *parents, leaf = MACRO_TASKS[t.kind].where(t)
                    dest = g
                    for name in parents:
                        dest = dest.require_group(name)
                    with h5py.File(t.path, "r") as src:
                        src.copy(src[t.kind], dest, name=leaf)
    return store
