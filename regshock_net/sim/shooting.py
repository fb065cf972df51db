"""Periodic steady state by shooting on the exact (event-exact) period map.

The unknowns are the values of the energy stores at t = 0 (across of inerters/capacitors, flow
of springs/inductors); positions and the inputs' exosystem are not unknowns (the exosystem is
periodic by construction). A network without switches needs one linear solve; with switches,
the first period from rest is the orbit when its start lands on it (an engaged clutch locks
the generator to the input), else plain periods and then Newton iterations on the period map
with the exact monodromy of the switched run (``monodromy``; forward differences where it is
not defined), each stopping as soon as the stores return to 1e-13; where Newton's line search
stalls, a trust-region least-squares iteration on the same map and Jacobian. A network whose
guards read displacements (contacts with gaps) settles instead (``settled_orbit``).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.linalg import lstsq

from ..core.errors import SimulationError
from .model import Model
from .monodromy import monodromy
from .settled_orbit import reads_displacements, settled_orbit
from .threads import small_matrices
from .trajectory import WINDOW_SAMPLES, Trajectory, run, store_samples


MAX_RESIDUAL = 1e-8     # relative |s(T) - s(0)| above which no periodic orbit was found


@small_matrices
def periodic_orbit(model: Model, T: float, periods: int = 1) -> tuple[Trajectory, float]:
    """Trajectory over `periods` periods starting on the periodic orbit, and the orbit's
    relative residual |s(T) - s(0)| / |s|. SimulationError if there is no such orbit (an
    undamped network driven at resonance, a free mass under a force with a mean): the
    residual is then large or the stores are not finite."""
    if reads_displacements(model):        # positions are part of the orbit: let the run settle
        return settled_orbit(model, T, periods, MAX_RESIDUAL)
    last = None
    if not model.switches:
        stores = _linear_orbit(model, T)
    else:
        stores, last = _newton_orbit(model, T)
    if not all(np.isfinite(v) for v in stores.values()):
        raise SimulationError("steady_state did not converge: no periodic orbit (the residual is not finite: an "
                              "undamped resonance or a free body driven with a mean); use a transient")
    traj = last if periods == 1 and last is not None else \
        run(model, periods * T, stores=stores, mode=None if last is None else _end(last))
    residual = _residual(model, traj, stores, T)
    if not residual <= MAX_RESIDUAL:
        raise SimulationError(f"steady_state did not converge: no periodic orbit (residual {residual:.2e} "
                              f"after shooting; an undamped resonance or a free body driven with a mean grows "
                              f"without bound); use a transient (simulate --t-end ...)")
    return traj, residual


def _weights(model: Model, names: list[str]) -> np.ndarray:
    """sqrt(|C|) per store (L of a coil, C of a capacitor, m, J, 1/k): a store vector times
    these holds sqrt(2 x energy) in every entry, so norms and Newton steps weigh a 5e7 A coil
    current and a 1e-5 V capacitor voltage of one network alike (plain norms let the current
    hide a wrong voltage: a bridge with its impedances scaled by 1e-12 reached an orbit 3.6 %
    off at a residual of 5e-14)."""
    coef = {b.name: abs(model.coef(b.coef)) for bs in model.store_branches.values() for b in bs}
    w = np.sqrt(np.array([coef[n] for n in names], dtype=float))
    return np.where(w > 0, w, 1.0)


def _store_vector(model: Model, traj: Trajectory, t: float, names: list[str]) -> np.ndarray:
    seg = next(s for s in reversed(traj.segments) if s.t0 <= t)
    aug = model.augmented(seg.key)
    z = aug.propagate(t - seg.t0, seg.z0) if t > seg.t0 else seg.z0
    vals = model.store_values(seg.key, z)
    return np.array([vals.get(n, 0.0) for n in names])


def _residual(model: Model, traj: Trajectory, stores: dict, T: float) -> float:
    """|s(T) - s(0)| relative to the largest store vector along the orbit, both weighted by
    ``_weights`` (sampled at the times where the window samples the stored energy,
    ``WINDOW_SAMPLES``: one sampling serves both)."""
    names = list(stores)
    w = _weights(model, names)
    s0 = w * _store_vector(model, traj, 0.0, names)
    s1 = w * _store_vector(model, traj, T, names)
    gap = float(np.linalg.norm(s1 - s0))
    if gap == 0.0:                           # an orbit closed to the bit: 0 whatever the scale
        return 0.0
    scale = max(np.linalg.norm(s0), np.linalg.norm(s1))
    col = {n: i for i, n in enumerate(names)}
    for _, aug, V in store_samples(traj, np.linspace(0, T, WINDOW_SAMPLES)):
        rows_of = aug.store_rows[0]
        if rows_of != names:                 # the store vector in the order of `names`
            pick = [(col[n], k) for k, n in enumerate(rows_of) if n in col]
            S = np.zeros((len(names), V.shape[1]))
            S[[i for i, _ in pick]] = V[[k for _, k in pick]]
            V = S
        if V.size:
            V = w[:, None] * V
            scale = max(scale, float(np.sqrt(np.max(np.sum(V * V, axis=0)))))
    return float(gap / max(scale, 1e-300))


def _linear_orbit(model: Model, T: float) -> dict[str, float]:
    key = model.mode_key(None)
    aug = model.augmented(key)
    Phi = aug.phi(T)
    xi0 = model.exo.state_at(0.0)
    # in weighted states (sqrt(|C|) x: sqrt(2 x energy) each, ``_weights``), so a network's
    # currents and voltages of very different sizes are solved and judged alike
    w = _weights(model, [b.name for b in model.system(key).states])
    Phi_w = w[:, None] * Phi[aug.xs, aug.xs] / w[None, :]
    A = np.eye(aug.n) - Phi_w
    b = w * (Phi[aug.xs, aug.xis] @ xi0)
    x0 = np.zeros(aug.n)
    if aug.n:                    # I - Phi is judged against its terms (1 and |Phi| ~ 1), not itself
        U, S, Vt = np.linalg.svd(A)
        keep = S > 1e-10 * (1.0 + np.linalg.norm(Phi_w, 2))
        x0 = Vt[keep].T @ ((U[:, keep].T @ b) / S[keep])
    if aug.n and np.linalg.norm(A @ x0 - b) > 1e-8 * max(np.linalg.norm(b), 1e-300):
        residual = np.linalg.norm(A @ x0 - b) / max(np.linalg.norm(b), 1e-300)
        raise SimulationError(f"steady_state did not converge: no periodic orbit (residual {residual:.2e}; the "
                              f"input drives a mode the network does not damp: an undamped resonance, or a free "
                              f"body pushed with a mean); use a transient (simulate --t-end ...)")
    z = np.concatenate([x0 / w if aug.n else x0, np.zeros(aug.N), xi0])
    return model.store_values(key, z)


def _period_map(model: Model, T: float, names: list[str], s: np.ndarray, mode=None
                ) -> tuple[np.ndarray, Trajectory]:
    """s(T) and the run of one period from stores s, continuing in `mode` (the mode the last
    period ended in) where s is consistent with it: on the orbit the state at T- goes on into
    the next period as it is, so no start-up jump may interrupt it (a coil's current through a
    conducting bridge would otherwise be cut to zero)."""
    traj = run(model, T, stores=dict(zip(names, s)), mode=mode)
    return _store_vector(model, traj, T, names), traj


def _end(traj: Trajectory):
    """The mode a run ended in."""
    return traj.segments[-1].key


def _jacobian(model: Model, T: float, names: list[str], s: np.ndarray, F: np.ndarray, traj: Trajectory,
              scale: float, w: np.ndarray) -> np.ndarray:
    """d(s(T) - s)/ds at s: the exact monodromy of the run `traj` from s where it is defined
    (no jump at the start, transversal single crossings), else forward differences; `scale`
    is the weighted size |w s| (``_weights``)."""
    start = _store_vector(model, traj, 0.0, names)
    if np.linalg.norm(w * (start - s)) <= 1e-12 * scale:
        mono = monodromy(model, traj, names)
        if mono is not None:
            return mono - np.eye(len(s))
    J = np.empty((len(s), len(s)))
    for j in range(len(s)):
        h = 1e-7 * max(abs(s[j]), scale * 1e-3 / w[j])
        shifted = s.copy()
        shifted[j] += h
        J[:, j] = (_period_map(model, T, names, shifted, _end(traj))[0] - shifted - F) / h
    return J


def _newton_orbit(model: Model, T: float, max_iter: int = 40, plain: int = 3
                  ) -> tuple[dict[str, float], Trajectory]:
    """The stores on the orbit and the one-period trajectory from them.

    The first period runs from rest (or the network's initial values): its start's jump makes
    the stores consistent, s(0+), and if s(T) = s(0+) to 1e-13 that run already is the orbit
    (a generator an engaged clutch locks to the input from t = 0 on). Otherwise up to `plain`
    plain periods from s(T) on, stopping as soon as one returns its stores to 1e-13, then
    Newton on the period map from the last of them."""
    names = [b.name for bs in model.store_branches.values() for b in bs]
    w = _weights(model, names)
    size = lambda v: float(np.linalg.norm(w * v))          # noqa: E731  (sqrt(2 x energy) units)
    traj = run(model, T)
    s0 = _store_vector(model, traj, 0.0, names)
    s = _store_vector(model, traj, T, names)
    if size(s - s0) <= 1e-13 * max(size(s0), 1e-300):
        # the trajectory from s(0+) itself: a start from stores already consistent jumps by nothing
        return dict(zip(names, s0)), dataclasses.replace(traj, initial_jump_energy=0.0)
    sT, traj = _period_map(model, T, names, s, _end(traj))
    F = sT - s
    for _ in range(plain - 1):              # plain periods pull toward the orbit
        if size(F) <= 1e-13 * max(size(s), 1e-300):
            break
        s = sT
        sT, traj = _period_map(model, T, names, s, _end(traj))
        F = sT - s
    scale = max(size(s), 1e-300)
    for _ in range(max_iter):
        if size(F) <= 1e-13 * scale:
            break
        J = _jacobian(model, T, names, s, F, traj, scale, w)
        step = lstsq(w[:, None] * J / w[None, :], -w * F)[0] / w       # Newton in weighted stores
        lam = 1.0
        while True:                          # backtracking; the accepted trial's residual is kept
            trial = s + lam * step
            sT, traj_trial = _period_map(model, T, names, trial, _end(traj))
            F_trial = sT - trial
            if size(F_trial) < size(F) or lam <= 1e-3:
                s, F, traj = trial, F_trial, traj_trial
                break
            lam /= 2
    if size(F) > 1e-13 * scale:
        found = _trust_region_orbit(model, T, names, s, _end(traj), w)
        if found is None:
            raise SimulationError(f"steady_state: shooting did not converge (residual "
                                  f"{size(F) / scale:.2e} after Newton and a trust-region iteration); "
                                  f"try a transient")
        s, traj = found
    return dict(zip(names, s)), traj


def _trust_region_orbit(model: Model, T: float, names: list[str], s: np.ndarray, mode, w: np.ndarray,
                        max_maps: int = 200):
    """(stores, trajectory) of the orbit by a trust-region least-squares iteration on the period
    map (scipy's 'trf', with the exact monodromy), where Newton's line search stalls: a heavy
    flywheel whose speed the map contracts by 1e-4 per period, with a kink where the input
    starts to touch it. In the weighted stores x = w s (``_weights``). None if that does not
    reach 1e-13 either."""
    from scipy.optimize import least_squares
    runs: dict[bytes, tuple[np.ndarray, Trajectory]] = {}

    def period(x: np.ndarray) -> tuple[np.ndarray, Trajectory]:
        if x.tobytes() not in runs:
            runs[x.tobytes()] = _period_map(model, T, names, x / w, mode)
        return runs[x.tobytes()]

    def residual(x: np.ndarray) -> np.ndarray:
        return w * period(x)[0] - x

    def jacobian(x: np.ndarray) -> np.ndarray:
        sT, traj = period(x)
        J = _jacobian(model, T, names, x / w, sT - x / w, traj, max(np.linalg.norm(x), 1e-300), w)
        return w[:, None] * J / w[None, :]
    fit = least_squares(residual, w * s, jac=jacobian, method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=max_maps)
    x = fit.x
    if not np.linalg.norm(residual(x)) <= 1e-13 * max(np.linalg.norm(x), 1e-300):
        return None
    return x / w, period(x)[1]
