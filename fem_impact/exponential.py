"""A modal integrating-factor method: the linear elastic part solved exactly.

The reduced equations M(x) ẍ = Q(x, ẋ) are split as ẍ = −M₀⁻¹K x + r(x, ẋ), with M₀ the
mass matrix at t = 0. In the modes of (M₀, K), x = Φη, the linear part is a set of
oscillators η̈ = −Ω²η whose flow E(τ) is known in closed form. Writing the state as
s(t) = E(t − t₀) w(t), w obeys w' = E(−(t − t₀)) [0, Φᵀ r] (Lawson's integrating factor),
which an embedded Runge–Kutta pair integrates with steps limited by the contact force's
time scale instead of the stability limit of the highest mode. Dense output and events
work on y(t) = map(E(t − t₀) w(t)) exactly as for the plain methods.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import DOP853
from scipy.linalg import eigh


@dataclass(frozen=True)
class LinearPart:
    """Modes of the linearised system: Φ (M₀-orthonormal), Ω (rad/s), Φᵀ M₀."""
    modes: np.ndarray
    frequencies: np.ndarray
    projector: np.ndarray

    @classmethod
    def from_matrices(cls, mass, stiffness):
        lam, phi = eigh(stiffness, mass)
        return cls(phi, np.sqrt(np.clip(lam, 0.0, None)), phi.T @ mass)

    def flow(self, tau):
        """cos(Ωτ), sin(Ωτ)/Ω, Ω sin(Ωτ) (Ω = 0 gives 1, τ, 0)."""
        w = self.frequencies
        c, s = np.cos(w * tau), np.sin(w * tau)
        sinc = np.where(w > 0, s / np.where(w > 0, w, 1.0), tau)
        return c, sinc, w * s


class ModalExponential:
    """OdeSolver-like wrapper (step, dense_output, t, t_old, y, status, nfev)."""

    needs_linear_part = True

    def __init__(self, fun, t0, y0, t_bound, *, rtol, atol, max_step, linear: LinearPart):
        self.fun, self.linear, self.t0 = fun, linear, t0
        self.n = linear.modes.shape[0]
        w0 = self._to_modal(np.asarray(y0, float))
        self.inner = DOP853(self._w_rhs, t0, w0, t_bound, rtol=rtol,
                            atol=self._modal_atol(np.broadcast_to(atol, np.shape(y0))), max_step=max_step)

    def _to_modal(self, y):
        n, P = self.n, self.linear.projector
        return np.concatenate([P @ y[:n], P @ y[n:2 * n], y[2 * n:]])

    def _from_modal(self, s):
        n, phi = self.n, self.linear.modes
        return np.concatenate([phi @ s[:n], phi @ s[n:2 * n], s[2 * n:]])

    def _modal_atol(self, atol):
        n, P, w = self.n, np.abs(self.linear.projector), self.linear.frequencies
        a_eta, a_vel = P @ atol[:n], P @ atol[n:2 * n]
        return np.concatenate([np.maximum(a_eta, a_vel / np.where(w > 0, w, np.inf)),
                               np.maximum(a_vel, w * a_eta), atol[2 * n:]])

    def _state(self, t, w):
        """Modal state s = E(t − t₀) w."""
        n = self.n
        c, sinc, ws = self.linear.flow(t - self.t0)
        eta, vel = w[:n], w[n:2 * n]
        return np.concatenate([c * eta + sinc * vel, -ws * eta + c * vel, w[2 * n:]])

    def _w_rhs(self, t, w):
        n = self.n
        s = self._state(t, w)
        dy = self.fun(t, self._from_modal(s))
        # r = ẍ + M₀⁻¹K x; in modes: Φᵀ M₀ r = Φᵀ M₀ ẍ + Ω² η
        forcing = self.linear.projector @ dy[n:2 * n] + self.linear.frequencies**2 * s[:n]
        c, sinc, _ = self.linear.flow(t - self.t0)
        return np.concatenate([-sinc * forcing, c * forcing, dy[2 * n:]])

    # --- the OdeSolver surface the driver uses ---
    @property
    def t(self):
        return self.inner.t

    @property
    def t_old(self):
        return self.inner.t_old

    @property
    def status(self):
        return self.inner.status

    @property
    def nfev(self):
        return self.inner.nfev

    @property
    def y(self):
        return self._from_modal(self._state(self.inner.t, self.inner.y))

    def step(self):
        return self.inner.step()

    def dense_output(self):
        inner = self.inner.dense_output()
        return lambda t: self._from_modal(self._state(t, inner(t)))
