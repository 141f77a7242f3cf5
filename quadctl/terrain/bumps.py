"""The bumps: smoothed white noise, as rough as the reference project's terrain relative to its
robot at the default level (4: bumps up to 23 % of the hip height, slopes up to 0.45).

A Gaussian filter's correlation length is searched so that the steepest slope of the surface
matches the level's ``max_slope``; the surface is then scaled to ``[0, bump_height]`` and faded to
zero over ``edge_fade`` at the border, where it meets the floor plane, so there is no cliff at the
heightfield's edge; with a spawn pad, it also fades in over ``edge_fade`` after the pad.
"""

from __future__ import annotations

import numpy as np

from quadctl.terrain.spec import LEVELS, TerrainSpec, surface_slope


class _Smoother:
    """Gaussian filters of one noise field, by FFT: the field's transform and the squared
    frequencies are computed once, each filter width then costs one inverse transform, written
    into the same buffers every call. (A bisection filters about 30 times; fresh temporaries of
    this size are handed back to the OS and page-faulted in again on every call, which took longer
    than the transforms themselves on the machine measured: README, Benchmarks.)"""

    def __init__(self, noise: np.ndarray) -> None:
        nrow, ncol = noise.shape
        ky = np.fft.fftfreq(nrow)[:, None]
        kx = np.fft.rfftfreq(ncol)[None, :]
        self._shape = noise.shape
        self._spectrum = np.fft.rfft2(noise)
        self._k2 = kx**2 + ky**2  # (nrow, ncol // 2 + 1) squared frequency [1/cell^2]
        self._kernel = np.empty_like(self._k2)
        self._product = np.empty_like(self._spectrum)
        self._rows_done = np.empty_like(self._spectrum)
        self._field = np.empty(noise.shape)

    def __call__(self, sigma_cells: float) -> np.ndarray:
        """The noise filtered by a Gaussian of standard deviation ``sigma_cells`` [cells], in a
        buffer that the next call overwrites."""
        kernel = np.multiply(-2.0 * (np.pi * sigma_cells) ** 2, self._k2, out=self._kernel)
        np.exp(kernel, out=kernel)
        np.multiply(self._spectrum, kernel, out=self._product)
        # np.fft.irfft2 is these two passes (numpy's irfftn), here with their outputs given.
        nrow, ncol = self._shape
        np.fft.ifft(self._product, nrow, -2, None, out=self._rows_done)
        return np.fft.irfft(self._rows_done, ncol, -1, None, out=self._field)


def _ramp(d: np.ndarray, width: float) -> np.ndarray:
    t = np.clip(d / width, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _edge_window(spec: TerrainSpec, shape: tuple[int, int]) -> np.ndarray:
    nrow, ncol = shape
    x = np.arange(ncol) * spec.resolution
    y = np.arange(nrow) * spec.resolution
    wx = _ramp(np.minimum(x, x[-1] - x), spec.edge_fade)
    wy = _ramp(np.minimum(y, y[-1] - y), spec.edge_fade)
    if spec.pad > 0:
        wx = wx * _ramp(x - spec.pad, spec.edge_fade)
    return wy[:, None] * wx[None, :]


def bumps(spec: TerrainSpec, rng: np.random.Generator) -> np.ndarray:
    """(nrow, ncol) heights of the bumps of ``spec`` [m]."""
    shape = spec.shape
    level = LEVELS[spec.level]
    smoothed = _Smoother(rng.standard_normal(shape))
    window = _edge_window(spec, shape)
    amp = spec.bump_height

    # The bisection's surfaces and their differences go into these; the one returned is fresh.
    scratch = np.empty(shape)
    nrow, ncol = shape
    work = (np.empty((nrow, ncol - 1)), np.empty((nrow - 1, ncol)))

    def surface(sigma_cells: float, out: np.ndarray | None = None) -> np.ndarray:
        field = smoothed(sigma_cells)
        low, high = field.min(), field.max()
        np.subtract(field, low, out=field)
        np.divide(field, high - low, out=field)  # in [0, 1]
        heights = np.multiply(amp, field, out=out)
        return np.multiply(heights, window, out=heights)

    # Steepness falls as the correlation length grows: bisect on log(sigma).
    lo, hi = np.log(0.5), np.log(200.0)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if surface_slope(surface(np.exp(mid), scratch), spec.resolution, work) > level.max_slope:
            lo = mid
        else:
            hi = mid
    return surface(np.exp(hi))
