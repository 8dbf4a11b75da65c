"""Fast batch evaluation of the FOH recursion (numpy/scipy only, no compiled code).

The reference recursion of :func:`afv_dynamics.model.stepper.propagate` is

    x_{k+1} = Phi x_k + (Gamma0 - Gamma1) u_k + Gamma1 u_{k+1},      k = 0 .. N-2,

one 28 x 28 matrix-vector product per step in a Python loop (~1.5 us/step). Here the
same recursion is evaluated *lifted* over blocks of ``block`` = r steps:

1. Block boundaries s_j = x_{rj}. Over one block the recursion is linear in the
   block's r + 1 input samples, s_{j+1} = Phi^r s_j + H [u_{rj}; ...; u_{rj+r}], so all
   reduced forcings g_j = H [...] are one GEMM on the (N/r, r m) reshaped input plus a
   small correction for the shared end sample. The boundary recursion
   s_{j+1} = Phi^r s_j + g_j (N/r terms) is solved by recursive doubling (cyclic
   reduction): pairs are folded with Phi^(2^l r), the half-length problem is solved,
   the odd terms are filled in; it ends in a short sequential loop.
2. Fill-in, chunk by chunk (bounded memory): with all block starts known, step i of
   every block of the chunk is one GEMM, x_{rj+i} = x_{rj+i-1} Phi^T + f_{rj+i-1}
   for all j at once (r - 1 GEMMs per chunk), f the FOH forcing of the chunk. The
   chunk is held step-major (slab i = step i of every block, contiguous) so that each
   GEMM accumulates in place onto the forcing (scipy's BLAS dgemm, beta = 1), then
   transposed into the (N, n) result.

Flops are ~4 n^2 + 4 n m per step (the reference: 2 n^2 + 4 n m) but in GEMMs of
hundreds of rows instead of Python-level matrix-vector products. Rounding differs from
the reference only in the summation order: agreement is ~1e-14 of the signal's
maximum on both presets (tests: ``test_batch.py``).

Modal decoupling (Phi = V diag(lambda) V^-1 and 28 scalar ``lfilter`` recursions) was
measured and rejected: slower here (~1.4 us/step, complex ``lfilter`` per channel) and
~1e-13..1e-12 off the reference (cond(V) ~ 5e2 on both presets, repeated eigenvalues
from the identical wheel stations).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg.blas import dgemm as _dgemm

from afv_dynamics.model.discretisation import FohDiscretisation
from afv_interfaces.errors import InputError

#: Block length r (steps per lifted block) and fill chunk (steps), chosen by measurement
#: (bench/bench_stepper.py --tune; flat between r = 8 and 32, chunks 4096..16384): the
#: fill's working set (one chunk of states, 8192 x 28 doubles = 1.8 MB) stays in cache.
DEFAULT_BLOCK = 16
DEFAULT_CHUNK = 8192
#: Below this many terms the boundary recursion runs sequentially.
_SEQUENTIAL_BELOW = 16


class BatchInputError(InputError):
    """Inputs of the batch propagator with the wrong shape or non-finite values."""


def _check(disc: FohDiscretisation, u: np.ndarray, x0: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    n, m = disc.gamma1.shape
    u = np.ascontiguousarray(u, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    if u.ndim != 2 or u.shape[1] != m or u.shape[0] < 1:
        raise BatchInputError(f'u: expected an array of shape (N >= 1, {m}) input samples, '
                              f'got shape {u.shape}')
    if x0.shape != (n,):
        raise BatchInputError(f'x0: expected shape ({n},), got {x0.shape}')
    return u, x0


def _solve_linear_recurrence(pt: np.ndarray, f: np.ndarray, x0: np.ndarray,
                             out: np.ndarray | None = None) -> np.ndarray:
    """Rows x_0 = x0, x_{k+1} = x_k pt + f_k (k < M) by recursive doubling; (M + 1, n)."""
    m_terms, n = f.shape
    x = np.empty((m_terms + 1, n)) if out is None else out
    x[0] = x0
    if m_terms < _SEQUENTIAL_BELOW:
        for k in range(m_terms):
            x[k + 1] = x[k] @ pt + f[k]
        return x
    half = m_terms // 2
    # x_{2j+2} = x_{2j} pt^2 + (f_{2j} pt + f_{2j+1})
    g = f[0:2 * half:2] @ pt
    g += f[1:2 * half:2]
    _solve_linear_recurrence(pt @ pt, g, x0, out=x[0::2])
    n_odd = (m_terms + 1) // 2
    odd = x[1::2]
    np.matmul(x[0:2 * n_odd:2], pt, out=odd)
    odd += f[0:2 * n_odd:2]
    return x


class LiftedPropagator:
    """Precomputed lifted operators of one discretisation (reuse for many records)."""

    def __init__(self, disc: FohDiscretisation, block: int = DEFAULT_BLOCK,
                 chunk: int = DEFAULT_CHUNK) -> None:
        if int(block) < 1:
            raise BatchInputError(f'block: expected a positive number of steps, got {block!r}')
        if int(chunk) < 1:
            raise BatchInputError(f'chunk: expected a positive number of steps, got {chunk!r}')
        self.disc = disc
        self.block = r = int(block)
        # Whole blocks per fill chunk (at least one).
        self.chunk = max(1, int(chunk) // r) * r
        n, m = disc.gamma1.shape
        self.n, self.m = n, m
        self.phi_t = np.ascontiguousarray(disc.phi.T)
        self.phi_f = np.asfortranarray(disc.phi)
        self.now_t = np.ascontiguousarray(disc.input_now.T)    # (Gamma0 - Gamma1)^T
        self.next_t = np.ascontiguousarray(disc.gamma1.T)      # Gamma1^T
        powers = [np.eye(n)]                                   # (Phi^T)^i, i = 0..r
        for _ in range(r):
            powers.append(powers[-1] @ self.phi_t)
        self.phi_t_block = powers[r]
        # g_j = sum_{k<r} (u_{rj+k} now_t + u_{rj+k+1} next_t) (Phi^T)^(r-1-k)
        h = np.zeros(((r + 1) * m, n))
        for k in range(r):
            h[k * m:(k + 1) * m] += self.now_t @ powers[r - 1 - k]
            h[(k + 1) * m:(k + 2) * m] += self.next_t @ powers[r - 1 - k]
        self.h_block = np.ascontiguousarray(h[:r * m])   # samples u_{rj} .. u_{rj+r-1}
        self.h_end = np.ascontiguousarray(h[r * m:])     # sample u_{r(j+1)}

    def block_starts(self, u: np.ndarray, x0: np.ndarray) -> np.ndarray:
        """States x_0, x_r, x_2r, ... (every block start up to N - 1); (N-1)//r + 1 rows."""
        r, m = self.block, self.m
        n_blocks = (u.shape[0] - 1) // r
        g = u[:n_blocks * r].reshape(n_blocks, r * m) @ self.h_block
        g += u[r:n_blocks * r + 1:r] @ self.h_end
        return _solve_linear_recurrence(self.phi_t_block, g, x0)

    def _fill(self, u: np.ndarray, starts: np.ndarray, a: int, b: int, x: np.ndarray,
              slabs: np.ndarray) -> None:
        """States of rows a..b-1 (a a block start) into x[0:b-a].

        ``slabs`` (r, chunk/r, n) is a work buffer: slab i holds step i of every block of
        the chunk, contiguous, so each fill step is one in-place GEMM
        slab_i <- slab_{i-1} Phi^T + f_i (BLAS dgemm with beta = 1 on the forcing).
        """
        r, n = self.block, self.n
        rows = b - a
        n_blocks = (rows + r - 1) // r
        slabs[0, :n_blocks] = starts[a // r:a // r + n_blocks]
        for i in range(1, min(r, rows)):
            cnt = (rows - 1 - i) // r + 1          # blocks with a row a + i + r j < b
            slab = slabs[i, :cnt]
            # forcing f_{a+i-1+rj} = u_{a+i-1+rj} (Gamma0-Gamma1)^T + u_{a+i+rj} Gamma1^T
            np.matmul(u[a + i - 1:a + i - 1 + r * cnt:r], self.now_t, out=slab)
            slab += u[a + i:a + i + r * cnt:r] @ self.next_t
            # slab^T (n, cnt), Fortran-contiguous: slab^T <- Phi slab_{i-1}^T + slab^T
            res = _dgemm(1.0, self.phi_f, slabs[i - 1, :cnt].T, beta=1.0, c=slab.T,
                         overwrite_c=True)
            if not np.may_share_memory(res, slab):    # BLAS wrapper made a copy
                slab[...] = res.T
        full = rows // r
        x[:full * r].reshape(full, r, n)[...] = slabs[:, :full].transpose(1, 0, 2)
        if rows > full * r:
            x[full * r:rows] = slabs[:rows - full * r, full]

    def _slabs(self, n_samples: int) -> np.ndarray:
        r = self.block
        return np.empty((r, (min(self.chunk, n_samples) + r - 1) // r, self.n))

    def propagate(self, u: np.ndarray, x0: np.ndarray, out: np.ndarray | None = None
                  ) -> np.ndarray:
        """States (N, n), same as :func:`~afv_dynamics.model.stepper.propagate`."""
        u, x0 = _check(self.disc, u, x0)
        n_samples = u.shape[0]
        x = np.empty((n_samples, self.n)) if out is None else out
        starts = self.block_starts(u, x0)
        slabs = self._slabs(n_samples)
        for a in range(0, n_samples, self.chunk):
            b = min(n_samples, a + self.chunk)
            self._fill(u, starts, a, b, x[a:b], slabs)
        return x

    def outputs(self, u: np.ndarray, x0: np.ndarray, c: np.ndarray, d: np.ndarray
                ) -> np.ndarray:
        """Outputs y = C x + D u (N, p) without keeping the (N, n) states."""
        u, x0 = _check(self.disc, u, x0)
        c = np.asarray(c, dtype=float)
        d = np.asarray(d, dtype=float)
        if c.ndim != 2 or c.shape[1] != self.n or d.shape != (c.shape[0], self.m):
            raise BatchInputError(f'C, D: expected shapes (p, {self.n}) and (p, {self.m}), '
                                  f'got {c.shape} and {d.shape}')
        n_samples = u.shape[0]
        y = np.empty((n_samples, c.shape[0]))
        starts = self.block_starts(u, x0)
        slabs = self._slabs(n_samples)
        states = np.empty((min(self.chunk, n_samples), self.n))
        c_t, d_t = np.ascontiguousarray(c.T), np.ascontiguousarray(d.T)
        for a in range(0, n_samples, self.chunk):
            b = min(n_samples, a + self.chunk)
            xs = states[:b - a]
            self._fill(u, starts, a, b, xs, slabs)
            ya = y[a:b]
            np.matmul(xs, c_t, out=ya)
            ya += u[a:b] @ d_t
        return y


def propagate_fast(disc: FohDiscretisation, u: np.ndarray, x0: np.ndarray, *,
                   block: int = DEFAULT_BLOCK, chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """States (N, n) for inputs u (N, m) sampled every disc.dt, from x0 (n,).

    Drop-in for :func:`afv_dynamics.model.stepper.propagate` (the FOH recursion
    x_{k+1} = Phi x_k + (Gamma0 - Gamma1) u_k + Gamma1 u_{k+1}), evaluated lifted over
    blocks of ``block`` steps and filled in by chunks of ``chunk`` steps.
    """
    return LiftedPropagator(disc, block, chunk).propagate(u, x0)


def simulate_outputs_fast(disc: FohDiscretisation, u: np.ndarray, x0: np.ndarray,
                          c: np.ndarray, d: np.ndarray, *, block: int = DEFAULT_BLOCK,
                          chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """Outputs y = C x + D u (N, p) of the FOH recursion; states are not materialised.

    ``c`` (p, n), ``d`` (p, m): e.g. rows of ``model.C`` / ``model.D`` selected with
    ``model.output_indices(names)``.
    """
    return LiftedPropagator(disc, block, chunk).outputs(u, x0, c, d)
