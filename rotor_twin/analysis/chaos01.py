"""The 0-1 test for chaos (Gottwald & Melbourne), correlation method with modified MSD."""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import fft as sfft
from scipy.signal import resample_poly

from rotor_twin.analysis._results import ResultMixin
from rotor_twin.analysis.embedding import _check_int, as_series, choose_delay
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError

__all__ = ["Chaos01Result", "chaos01_test", "subsample_step"]


@dataclass(frozen=True)
class Chaos01Result(ResultMixin):
    """Result of the 0-1 test: K near 1 for chaos, near 0 for regular dynamics."""

    K: float                                   # median of K_c over c
    K_per_c: np.ndarray = field(repr=False)    # K_c for every c
    c: np.ndarray = field(repr=False)          # the frequencies c used
    step: int = 1                              # subsampling step applied to the input
    step_rule: str = "given"
    n_samples: int = 0                         # length of the subsampled series
    n_cut: int = 0                             # largest n in the mean-square displacement
    seed: int = 0


def subsample_step(x, rule: str = "ami") -> tuple[int, str]:
    """Subsampling step for the 0-1 test: the first-AMI-minimum delay of x (at least 1).

    Returns ``(step, description)``. ``rule="ami"`` takes the delay chosen by
    :func:`~rotor_twin.analysis.embedding.choose_delay` (first minimum of the average mutual
    information, or the 1/e autocorrelation time if the AMI has no significant minimum). For an
    oscillatory signal that is about a quarter of its period, i.e. about four samples per
    dominant period; for a map it is 1 (no subsampling).
    """
    if rule != "ami":
        raise AnalysisInputError(f"rule must be 'ami', got {rule!r}")
    d = choose_delay(x)
    return max(1, int(d.delay)), f"ami:{d.method}"


def chaos01_test(x, *, subsample: int | str = "auto", n_c: int = 100,
                 c_range: tuple[float, float] = (math.pi / 5.0, 4.0 * math.pi / 5.0),
                 anti_alias: bool = True, n_cut: int | None = None,
                 seed: int = 0) -> Chaos01Result:
    """0-1 test for chaos of a scalar series: K ~ 1 chaotic, K ~ 0 regular (periodic, torus).

    Idea (Gottwald & Melbourne 2004, Proc. R. Soc. A 460, 603; implementation as recommended in
    Gottwald & Melbourne 2009, SIAM J. Appl. Dyn. Syst. 8, 129): drive the plane "translation"
    variables ``p_c(n) = sum_{j<=n} phi(j) cos(j c)``, ``q_c(n) = sum_{j<=n} phi(j) sin(j c)``
    with the observable phi. For regular dynamics (p, q) stay bounded; for chaotic dynamics
    they behave like a Brownian motion, so their mean-square displacement grows linearly in n.
    The test is equivalent to asking whether the power spectrum of phi has a continuous part
    at frequency c.

    Algorithm:

    1. Subsample (see below) to phi(1..N); choose ``n_c`` frequencies c uniformly at random in
       ``c_range`` = (pi/5, 4 pi/5) with a fixed ``seed`` (reproducible; the range avoids the
       resonances at c = 0 and c = pi).
    2. For each c compute p_c, q_c (cumulative sums) and the mean-square displacement
       ``M_c(n) = mean_j |z(j+n) - z(j)|^2`` with ``z = p + i q``, j = 1..N-n, for
       n = 1..n_cut, all at once with FFT autocorrelations (O(N log N) per c, vectorised over c).
    3. Modified MSD: ``D_c(n) = M_c(n) - (E phi)^2 (1 - cos n c) / (1 - cos c)`` removes the
       oscillatory term that the mean of phi contributes (GM 2009, eq. 3.5); it has the same
       growth rate and a cleaner signal.
    4. Correlation method: ``K_c = corr(n, D_c(n))`` over n = 1..n_cut (GM 2009, eq. 3.7);
       ``K = median_c K_c``. The median discards the few c that resonate with a frequency of a
       regular signal (K_c ~ 1 there).

    Knobs:

    * ``subsample``: the test needs data that are not oversampled. A finely sampled flow
      varies little from one sample to the next; phi(j) cos(jc) then averages out over short
      stretches for every c in the range and (p, q) look bounded even for chaos (false K ~ 0;
      GM 2009, Sec. 5). ``"auto"`` (default) subsamples with the step of
      :func:`subsample_step`: the first-AMI-minimum delay, about four samples per dominant
      period of an oscillatory signal, 1 for a map. An integer is used as given (1 = none).
    * ``n_cut``: default N/10 (GM 2009). Larger values use more of the asymptotic regime but
      the estimate of M_c(n) gets noisier as fewer pairs enter the mean.
    * ``n_c``: 100 values of c (GM 2009); the median is stable to a few per cent above ~50.

    Data: N of a few thousand (after subsampling) separates clean chaos from clean periodic
    signals well; K converges to 0 or 1 as N grows. Measurement noise adds a broadband spectral
    component and pushes K of a regular signal up (white noise alone gives K ~ 1): the (p, q)
    walk of a noisy periodic signal is bounded motion plus a slow diffusion whose share grows
    with N and with the noise power left after filtering. For an oversampled flow the
    anti-alias filter removes most of it (5-10 % noise on a periodic flow still gives K < 0.2
    at a few thousand subsampled points); for a map (step 1) nothing can be filtered and
    10 % noise on a periodic orbit already gives K ~ 0.8. The test cannot tell chaos from
    noise; pair it with a determinism check (e.g. the Lyapunov divergence curve) for measured
    data.
    """
    a = as_series(x, "x", min_length=32)
    n_c = _check_int(n_c, "n_c", 1, 100000)
    lo, hi = float(c_range[0]), float(c_range[1])
    if not (0.0 < lo < hi < math.pi):
        raise AnalysisInputError(f"c_range must satisfy 0 < low < high < pi, got {c_range!r}")
    if isinstance(subsample, str):
        if subsample != "auto":
            raise AnalysisInputError(f"subsample must be 'auto' or an integer >= 1, got "
                                     f"{subsample!r}")
        step, rule = subsample_step(a)
    else:
        step, rule = _check_int(subsample, "subsample", 1), "given"
    if step > 1 and anti_alias:
        # polyphase FIR low-pass (Kaiser window) at the new Nyquist frequency, then keep every
        # step-th sample; zero phase delay, no edge shift
        phi = resample_poly(a, 1, step)
    else:
        phi = a[::step]
    N = phi.size
    if N < 100:
        raise InsufficientDataError(
            f"the 0-1 test needs at least 100 samples after subsampling by {step}, got {N} "
            f"(give a longer series; a few thousand samples are recommended)")
    if np.ptp(phi) == 0.0:
        raise AnalysisInputError(f"x subsampled by {step} is constant; choose another subsample")
    if n_cut is None:
        n_cut = N // 10
    n_cut = _check_int(n_cut, "n_cut", 3, N // 2)

    rng = np.random.default_rng(seed)
    c = np.sort(rng.uniform(lo, hi, n_c))
    chunk = max(1, int(2 ** 22 // N))  # bound the memory of the (chunk, N) complex arrays
    Kc = np.concatenate([_kc(phi, c[i:i + chunk], n_cut) for i in range(0, n_c, chunk)])
    return Chaos01Result(K=float(np.median(Kc)), K_per_c=Kc, c=c, step=int(step),
                         step_rule=rule, n_samples=int(N), n_cut=int(n_cut), seed=int(seed))


@njit(cache=True)
def _translation(phi, c):  # pragma: no cover
    """z_c(m) = sum_{j<=m} phi(j) exp(i j c) for every c (rows), j = 1..N, and
    S2 = [0, cumsum |z|^2].

    exp(i j c) by rotation, re-anchored to the exact cos/sin every 128 steps (round-off
    stays ~1e-14; 10x faster than evaluating a complex exponential per j).
    """
    N = phi.size
    z = np.empty((c.size, N), dtype=np.complex128)
    S2 = np.empty((c.size, N + 1))
    for r in range(c.size):
        rot = complex(math.cos(c[r]), math.sin(c[r]))
        acc = 0.0 + 0.0j
        s2 = 0.0
        S2[r, 0] = 0.0
        w = rot
        for j in range(N):
            if j % 128 == 0:
                a = (j + 1) * c[r]
                w = complex(math.cos(a), math.sin(a))
            acc += phi[j] * w
            z[r, j] = acc
            s2 += acc.real * acc.real + acc.imag * acc.imag
            S2[r, j + 1] = s2
            w *= rot
    return z, S2


_KC_BLOCK_BYTES = 1 << 20   # complex work arrays of at most ~1 MB per block of c


def _kc(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """K_c for each c (correlation of n with the modified MSD D_c(n), n = 1..n_cut).

    The c are processed in blocks whose (block, nfft) complex arrays stay below ~1 MB: the
    numbers per c are those of one block of all c (each row is transformed on its own),
    but the temporaries are reused from the heap instead of being freshly mapped (and
    page-faulted) at every call, which was half the cost of one 100 x 4096 call.
    """
    phi = np.ascontiguousarray(phi, dtype=float)
    c = np.ascontiguousarray(c, dtype=float)
    N = phi.size
    nfft = 1 << int(math.ceil(math.log2(N + n_cut)))
    block = max(1, _KC_BLOCK_BYTES // (16 * nfft))
    if c.size <= block:
        return _kc_block(phi, c, n_cut, nfft)
    return np.concatenate([_kc_block(phi, c[i:i + block], n_cut, nfft)
                           for i in range(0, c.size, block)])


@functools.lru_cache(maxsize=8)
def _oscillatory_term(c_bytes: bytes, n_cut: int) -> tuple[np.ndarray, np.ndarray]:
    """(1 - cos(n c)) for n = 1..n_cut (rows: c) and 1 - cos(c), read-only, cached: the c of
    a fixed seed are the same at every call."""
    c = np.frombuffer(c_bytes, dtype=float)
    n = np.arange(1, n_cut + 1)
    num = 1.0 - np.cos(np.outer(c, n))
    den = (1.0 - np.cos(c))[:, None]
    num.setflags(write=False)
    den.setflags(write=False)
    return num, den


def _kc_block(phi: np.ndarray, c: np.ndarray, n_cut: int, nfft: int) -> np.ndarray:
    """:func:`_kc` for one block of c."""
    N = phi.size
    z, S2 = _translation(phi, c)
    n = np.arange(1, n_cut + 1)
    F = sfft.fft(z, nfft, axis=1)
    R = sfft.ifft(np.conj(F) * F, axis=1, overwrite_x=True)[:, 1: n_cut + 1]
    tot = (S2[:, N][:, None] - S2[:, n]) + S2[:, N - n] - 2.0 * R.real
    M = tot / (N - n)[None, :]
    Ephi = phi.mean()
    num, den = _oscillatory_term(c.tobytes(), int(n_cut))
    return _correlation_with_n(M - Ephi ** 2 * num / den, n)


def _correlation_with_n(D: np.ndarray, n: np.ndarray) -> np.ndarray:
    """K_c: the correlation of each row of the modified MSD ``D`` (rows: c) with ``n``."""
    xi = n - n.mean()
    Dc = D - D.mean(axis=1, keepdims=True)
    num = Dc @ xi
    den = np.sqrt(np.sum(Dc ** 2, axis=1) * np.sum(xi ** 2))
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
