"""Noise by example (``designer.fit``): the spectral model, the exemplar, round trips, photos.

Statistical tests use fixed seeds. Their tolerances are the issue's (dominant frequency 5 %,
orientation 3 degrees, bandwidth 15 %, weights 20 %); the margins they leave were measured
over seeds 1 to 5 of each round-trip spec (worst cases in the comments), and the fit itself
is deterministic for a given image.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import OpenImageIO as oiio
import pytest
from spec_helpers import make_spec
from typer.testing import CliRunner

from designer import render
from designer.cli import app
from designer.colormap import apply_colormap
from designer.fit import (
    MIN_SIDE,
    Exemplar,
    FitError,
    SectorModel,
    default_window,
    exemplar_colormap,
    fit,
    load_exemplar,
    segment_for,
)
from designer.fit.model import fit_mask
from designer.fit.refine import boundary_derivatives
from designer.imageio import ImageIOError
from designer.spec import NAMED_COLORMAPS, load_spec
from designer.spectrum import expected_welch_spectrum, fidelity, measured_spectrum
from designer.spectrum.analytic import spectrum_scale


def _write(path: Path, pixels: np.ndarray, kind: Any) -> Path:
    """Write pixels (H, W) or (H, W, C) with OpenImageIO as the given pixel type."""
    array = pixels if pixels.ndim == 3 else pixels[:, :, None]
    output = oiio.ImageOutput.create(str(path))
    assert output is not None, oiio.geterror()
    spec = oiio.ImageSpec(array.shape[1], array.shape[0], array.shape[2], kind)
    assert output.open(str(path), spec), output.geterror()
    assert output.write_image(np.ascontiguousarray(array)), output.geterror()
    output.close()
    return path


def _noise(seed: int = 3, size: int = 256, window: float = 1.0) -> np.ndarray:
    spec = make_spec([((20.0, 28.0), (10.0, 50.0), 1.0)], bandwidth=10.0, seed=seed)
    return render(spec, size, size, window=[0, 0, window, window], backend="cpu")


# --------------------------------------------------------------------------------------------
# The spectral model


SECTORS = [
    # (F_min, F_max, theta_min, theta_max, a)
    (24.0, 32.0, 30.0, 60.0, 16.0),  # a sector
    (40.0, 40.0, 45.0, 45.0, 10.0),  # one frequency, one direction
    (0.0, 20.0, 0.0, 360.0, 12.0),  # isotropic low-pass
    (60.0, 80.0, 100.0, 110.0, 8.0),  # narrow kernel
    (20.0, 120.0, 10.0, 60.0, 6.5),  # wide sector, narrow kernel
]


@pytest.mark.parametrize("sector", SECTORS)
def test_sector_model_is_the_expected_welch_spectrum(sector: tuple[float, ...]) -> None:
    """The fast model agrees with ``expected_welch_spectrum`` (the lag-domain computation)
    outside the 3 x 3 DC bins to < 1e-3 of the peak (measured 1e-5 to 7e-4)."""
    f_lo, f_hi, t_lo, t_hi, a = sector
    segment, spacing = 128, (1 / 512, 1 / 512)
    spec = make_spec([((f_lo, f_hi), (t_lo, t_hi), 1.0)], bandwidth=a)
    _, _, exact = expected_welch_spectrum(spec, (segment, segment), spacing, normalised=False)
    model = SectorModel(segment, spacing, a)
    sector = (f_lo, f_hi, t_lo, min(t_hi, t_lo + 180.0))
    fast = model.spectra([sector])[0] * spectrum_scale(spec, False)[0]
    outside = np.ones_like(exact, dtype=bool)
    centre = segment // 2
    outside[centre - 1 : centre + 2, centre - 1 : centre + 2] = False
    error = float(np.max(np.abs(fast - exact)[outside]) / np.max(exact))
    assert error < 1e-3, error


def test_sector_model_half_turn_is_isotropic() -> None:
    """A sector of 180 degrees has the spectrum of the full ring (spectra are point-symmetric)."""
    model = SectorModel(64, (1 / 256, 1 / 256), 12.0)
    half, shifted = model.spectra([(20.0, 30.0, 0.0, 180.0), (20.0, 30.0, 77.0, 257.0)])
    assert np.max(np.abs(half - shifted)) < 1e-3 * np.max(half)


def test_boundary_derivatives_match_finite_differences() -> None:
    """Analytic derivatives of a sector's spectrum with respect to its bounds (boundary strips)
    agree with central differences to 2 % of the largest derivative (measured < 1 %)."""
    segment, spacing = 128, (1 / 512, 1 / 512)
    model = SectorModel(segment, spacing, 10.0)
    mask = fit_mask(segment)
    sectors = np.array([[24.0, 40.0, 20.0, 70.0], [10.0, 30.0, 0.0, 180.0]])

    class Target:
        pass

    target: Any = Target()
    target.mask = mask
    values = model.spectra(sectors)[:, mask]
    analytic = boundary_derivatives(model, target, sectors, values)
    step = 1e-3
    for region in range(len(sectors)):
        for bound in range(4):
            up, down = sectors.copy(), sectors.copy()
            up[region, bound] += step
            down[region, bound] -= step
            central = (
                model.spectra(up[region : region + 1])[0][mask]
                - model.spectra(down[region : region + 1])[0][mask]
            ) / (2 * step)
            error = np.max(np.abs(central - analytic[region, bound])) / np.max(np.abs(central))
            assert error < 0.02, (region, bound, error)


# --------------------------------------------------------------------------------------------
# The exemplar


def test_grey_exemplar_reads_8_bit_16_bit_and_float_alike(tmp_path: Path) -> None:
    noise = _noise()
    unit = np.clip(0.5 + noise / 6.0, 0.0, 1.0)
    eight = _write(tmp_path / "n8.png", np.round(unit * 255).astype(np.uint8), oiio.UINT8)
    sixteen = _write(tmp_path / "n16.png", np.round(unit * 65535).astype(np.uint16), oiio.UINT16)
    floats = _write(tmp_path / "n.tif", unit.astype(np.float32), oiio.FLOAT)
    greys = [load_exemplar(path).grey for path in (eight, sixteen, floats)]
    # the same image up to 8-bit quantisation (1/255 of a grey range of ~1 is ~1/70 of its std)
    assert np.max(np.abs(greys[0] - greys[2])) < 0.05
    assert np.max(np.abs(greys[1] - greys[2])) < 1e-3
    exemplar = load_exemplar(eight)
    assert exemplar.window == (0.0, 0.0, 1.0, 1.0)
    assert exemplar.source == str(eight)
    assert abs(float(exemplar.grey.mean())) < 1e-9 and abs(float(exemplar.grey.std()) - 1) < 1e-9


def test_colour_exemplar_uses_its_principal_component(tmp_path: Path) -> None:
    """Noise coloured with a two-colour ramp: the greyscale is the noise itself (up to the
    clamp at +-3 sigma and the trend removal), correlation > 0.99, sign along the luminance."""
    noise = _noise()
    ramp = ((0.0, (0.1, 0.2, 0.6)), (1.0, (0.9, 0.8, 0.3)))
    colours = apply_colormap(noise, ramp)
    exemplar = load_exemplar(colours)
    correlation = np.corrcoef(exemplar.grey.ravel(), noise.ravel())[0, 1]
    assert correlation > 0.99
    direction = np.array([0.8, 0.6, -0.3])
    assert abs(abs(exemplar.axis @ direction / np.linalg.norm(direction)) - 1) < 1e-3


def test_rgba_and_grey_alpha_drop_the_alpha(tmp_path: Path) -> None:
    grey = np.clip(0.5 + _noise() / 6.0, 0, 1).astype(np.float32)
    alpha = np.full_like(grey, 0.25)
    with_alpha = load_exemplar(np.stack([grey, alpha], axis=-1)).grey
    rgba = load_exemplar(np.stack([grey, grey, grey, alpha], axis=-1)).grey
    plain = load_exemplar(grey).grey
    assert np.allclose(with_alpha, plain) and np.allclose(rgba, plain)


def test_non_square_exemplar_window_and_fit() -> None:
    """A 320 x 128 exemplar covers [0, 0, 1, 0.4] by default; the fit keeps that window."""
    spec = make_spec([((30.0, 36.0), (0.0, 360.0), 1.0)], bandwidth=10.0, seed=2)
    noise = render(spec, 320, 128, window=[0, 0, 1, 0.4], backend="cpu")
    assert default_window((128, 320)) == (0.0, 0.0, 1.0, 0.4)
    result = fit(noise, regions=4)
    assert result.spec.view.window == (0.0, 0.0, 1.0, 0.4)
    assert result.segment == segment_for((128, 320)) == 32
    # the truth is one isotropic band: the fit is the best band, up to the refinement's path
    assert result.fidelity < result.baseline_fidelity + 0.005
    mean = np.mean([sum(r.frequency) / 2 for r in result.spec.regions])
    assert 24 < mean < 42, result.spec.regions


def test_large_exemplar_is_resampled_to_the_analysis_size() -> None:
    big = np.clip(0.5 + _noise(size=640) / 6, 0, 1)[:, :600]
    exemplar = load_exemplar(big, size=300)
    assert exemplar.shape == (300, 281) and exemplar.source_shape == (640, 600)
    assert exemplar.window == default_window((640, 600))


def test_bad_exemplars_are_one_line_errors_naming_the_file(tmp_path: Path) -> None:
    constant = _write(tmp_path / "flat.png", np.full((80, 80), 128, np.uint8), oiio.UINT8)
    tiny = _write(
        tmp_path / "tiny.png", (np.arange(32 * 32) % 7).reshape(32, 32).astype(np.uint8), oiio.UINT8
    )
    text = tmp_path / "notes.png"
    text.write_text("not an image\n")
    ramp = np.linspace(0, 1, 100 * 100).reshape(100, 100).astype(np.float32)
    gradient = _write(tmp_path / "ramp.tif", ramp, oiio.FLOAT)
    cases: list[tuple[Any, type[Exception], tuple[str, ...]]] = [
        (constant, FitError, ("flat.png", "constant")),
        (tiny, FitError, ("tiny.png", "32x32", f"at least {MIN_SIDE}x{MIN_SIDE}")),
        (text, ImageIOError, ("notes.png",)),
        (tmp_path / "missing.png", ImageIOError, ("missing.png", "no such file")),
        (gradient, FitError, ("ramp.tif", "no texture")),
        (np.full((80, 80), np.nan), FitError, ("<array>", "finite")),
    ]
    for image, kind, words in cases:
        with pytest.raises(kind) as caught:
            fit(image)
        message = str(caught.value)
        assert "\n" not in message
        for word in words:
            assert word in message, (word, message)


def test_bad_options_name_the_field_and_range() -> None:
    image = np.clip(0.5 + _noise(size=128) / 6, 0, 1)
    for kwargs, words in (
        ({"regions": 17}, ("regions", "17", "1 to 16")),
        ({"regions": 0}, ("regions", "0", "1 to 16")),
        ({"size": 10}, ("size", "10", f"{MIN_SIDE} to")),
        ({"window": [0, 0, -1, 1]}, ("window", "x0 < x1")),
    ):
        with pytest.raises(FitError) as caught:
            fit(image, **kwargs)
        for word in words:
            assert word in str(caught.value), (word, str(caught.value))


def test_colormap_recovers_the_colormap_of_a_rendered_noise() -> None:
    """An exemplar that *is* a colormapped render (viridis, 8-bit display mapping): each fitted
    stop is within 0.06 (of 1) per channel of viridis at its position; the noise is close to
    Gaussian with 64 impulses per kernel, so the quantiles land on the stops (measured 0.03)."""
    noise = _noise(seed=5, size=512, window=4.0)
    stops = [
        (p, tuple(int(c[i : i + 2], 16) / 255 for i in (1, 3, 5)))
        for p, c in NAMED_COLORMAPS["viridis"]
    ]
    colours = apply_colormap(noise, stops)
    fitted = exemplar_colormap(load_exemplar(colours, window=[0, 0, 4, 4]))
    positions = [p for p, _ in fitted]
    assert positions == sorted(positions) and positions[0] == 0.0 and positions[-1] == 1.0
    from designer.colormap import lookup

    for position, hex_colour in fitted:
        got = np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
        expected = lookup(np.array([position]), stops)[0]
        assert np.max(np.abs(got - expected)) < 0.06, (position, got, expected)


def test_colormap_of_a_grey_exemplar_follows_its_histogram() -> None:
    """A grey exemplar whose values are a monotone (squared) function of Gaussian noise: the
    stop at u is grey at the exemplar's value at quantile Phi(6 (u - 1/2))."""
    noise = _noise(seed=6, size=384, window=3.0)
    grey = ((np.clip(noise, -3, 3) + 3) / 6) ** 2
    fitted = exemplar_colormap(load_exemplar(grey, window=[0, 0, 3, 3]))
    for position, hex_colour in fitted[1:-1]:
        level = int(hex_colour[1:3], 16) / 255
        assert hex_colour[1:3] == hex_colour[3:5] == hex_colour[5:7]
        expected = ((6 * (position - 0.5) + 3) / 6) ** 2
        assert abs(level - expected) < 0.03, (position, level, expected)


# --------------------------------------------------------------------------------------------
# Round trips: noise rendered from a known spec refits to it


def _mean_frequency(frequency: tuple[float, float]) -> float:
    """Mean F of an area-uniform band (its dominant frequency): 2/3 (b^3 - a^3) / (b^2 - a^2)."""
    low, high = frequency
    if high <= low:
        return high
    return (2.0 / 3.0) * (high**3 - low**3) / (high**2 - low**2)


def _centre(orientation: tuple[float, float]) -> float:
    return (0.5 * (orientation[0] + orientation[1])) % 180.0


def _angle(first: float, second: float) -> float:
    difference = abs(first - second) % 180.0
    return min(difference, 180.0 - difference)


ROUND_TRIPS = {
    # name: (regions ((F_min, F_max), (theta_min, theta_max), weight), bandwidth)
    "single band": ([((40.0, 56.0), (0.0, 360.0), 1.0)], 12.0),
    "anisotropic pair": (
        [((44.0, 52.0), (20.0, 40.0), 1.0), ((28.0, 36.0), (105.0, 125.0), 0.6)],
        8.0,
    ),
    "three-region mixture": (
        [
            ((20.0, 28.0), (0.0, 360.0), 1.0),
            ((60.0, 70.0), (20.0, 40.0), 0.5),
            ((40.0, 40.0), (100.0, 100.0), 0.5),
        ],
        10.0,
    ),
    "low-pass": ([((0.0, 32.0), (0.0, 360.0), 1.0)], 8.0),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ROUND_TRIPS))
def test_round_trip_refits_the_spec(name: str) -> None:
    """A 1024^2 render over [0, 0, 2, 2] (spacing 1/512: 128-pixel Welch segments give bins of
    4 cycles per unit, 225 segments) refits to its spec: as many regions, each one's mean
    frequency within 5 %, orientation centre within 3 degrees (isotropic stays isotropic),
    weight within 20 %, and the bandwidth within 15 %. Seed 1; over seeds 1-5 the worst
    errors were: mean F 0.9 %, theta 0.7 degrees, weight 8 % (the mixture's single-direction
    region), bandwidth 8.6 % (the low-pass band, whose shape changes least with a).

    Harder cases stay out of this test on purpose, stated here: a single-direction,
    single-frequency region is a blob whose width is ``a``, and a small sector seen through
    a narrower kernel looks nearly the same; a pair with such a region ([48, 48] x [30, 30],
    a = 10) refit to a within 8 % for 4 seeds of 5, 17 % for one. A low-pass band [0, 24] at
    a = 8 gave up to 14 %."""
    regions, bandwidth = ROUND_TRIPS[name]
    spec = make_spec(regions, bandwidth=bandwidth, seed=1)
    noise = render(spec, 1024, 1024, window=[0, 0, 2, 2], backend="cpu")
    result = fit(noise, regions=8, window=[0, 0, 2, 2], size=1024)
    fitted = result.spec.regions
    assert len(fitted) == len(regions), fitted
    assert abs(result.spec.kernel.bandwidth / bandwidth - 1) < 0.15, result.spec.kernel
    total = sum(weight for *_, weight in regions)
    unmatched = list(fitted)
    for frequency, orientation, weight in regions:
        isotropic = orientation[1] - orientation[0] >= 360

        def distance(
            region: Any,
            frequency: Any = frequency,
            orientation: Any = orientation,
            isotropic: bool = isotropic,
        ) -> float:
            radial = abs(_mean_frequency(region.frequency) / _mean_frequency(frequency) - 1)
            angular = (
                0.0
                if isotropic
                else _angle(_centre(region.orientation), _centre(orientation)) / 30.0
            )
            return radial + angular

        match = min(unmatched, key=distance)
        unmatched.remove(match)
        error_f = abs(_mean_frequency(match.frequency) / _mean_frequency(frequency) - 1)
        assert error_f < 0.05, (frequency, match)
        if isotropic:
            assert match.is_isotropic, match
        else:
            assert _angle(_centre(match.orientation), _centre(orientation)) < 3.0, match
        assert abs(match.weight / (weight / total) - 1) < 0.20, (weight / total, match)
    assert result.fidelity < 0.1  # a correct noise at this size scores ~0.02-0.04


# --------------------------------------------------------------------------------------------
# Photographs: scikit-image's textures


@pytest.mark.slow
@pytest.mark.parametrize("texture", ["brick", "grass", "gravel"])
def test_photo_fit_beats_the_best_isotropic_band(texture: str) -> None:
    """The fitted spec's noise, rendered at the exemplar's size over its window, has a measured
    spectrum closer (TV) to the exemplar's than the best single isotropic band's noise has.
    Measured (seed 0 renders, 512^2, 128-pixel segments): brick 0.26 vs 0.59, grass 0.11 vs
    0.27, gravel 0.09 vs 0.20. The fit's analytic TV figures (0.22, 0.08, 0.07) are lower by
    the rendered noise's own estimation error (49 Welch segments: ~0.02-0.04), hence the 0.08
    allowed between the two."""
    from skimage import data

    image = getattr(data, texture)()
    result = fit(image)
    assert 1 <= len(result.spec.regions) <= 8
    assert result.fidelity < result.baseline_fidelity
    height, width = result.exemplar.shape
    spacing = result.exemplar.spacing
    scores = []
    for spec in (result.spec, result.baseline):
        noise = render(spec, width, height, backend="cpu")
        _, _, synthesized = measured_spectrum(noise, spacing, result.segment)
        scores.append(fidelity(result.exemplar_spectrum, synthesized))
    fitted_score, baseline_score = scores
    assert fitted_score < baseline_score - 0.05, scores
    assert abs(fitted_score - result.fidelity) < 0.08, (fitted_score, result.fidelity)


# --------------------------------------------------------------------------------------------
# Command line


def _exemplar_png(path: Path, bits: int = 16) -> Path:
    spec = make_spec([((24.0, 30.0), (60.0, 80.0), 1.0)], bandwidth=9.0, seed=4)
    unit = np.clip(0.5 + render(spec, 256, 192, window=[0, 0, 1, 0.75], backend="cpu") / 6, 0, 1)
    if bits == 16:
        return _write(path, np.round(unit * 65535).astype(np.uint16), oiio.UINT16)
    return _write(path, np.round(unit * 255).astype(np.uint8), oiio.UINT8)


def test_cli_fit_writes_the_spec_and_prints_the_quality(tmp_path: Path) -> None:
    image = _exemplar_png(tmp_path / "ex.png")
    output = tmp_path / "out" / "fitted.json"
    result = CliRunner().invoke(app, ["fit", str(image), "-o", str(output), "--regions", "3"])
    assert result.exit_code == 0, result.output
    spec = load_spec(output)
    assert 1 <= len(spec.regions) <= 3
    assert spec.name == "ex" and spec.view.window == (0.0, 0.0, 1.0, 0.75)
    assert "fit quality (TV distance" in result.output and "isotropic band" in result.output
    import re

    quality = re.search(r"0 = identical\): ([0-9.]+); best single.*: ([0-9.]+)\n", result.output)
    assert quality is not None, result.output
    fitted, band = float(quality.group(1)), float(quality.group(2))
    assert 0 <= fitted < band <= 1
    region = spec.regions[0]
    assert 18 < _mean_frequency(region.frequency) < 36 and 55 < _centre(region.orientation) < 85


@pytest.mark.parametrize(
    ("make", "args", "words"),
    [
        ("flat", [], ("flat.png", "constant")),
        ("tiny", [], ("tiny.png", "allowed: at least")),
        ("text", [], ("notes.png",)),
        ("missing", [], ("missing.png",)),
        ("good", ["--regions", "17"], ("--regions", "1 to 16")),
        ("good", ["--size", "10"], ("--size", "64 to 4096")),
        ("good", ["--window", "0", "0", "0", "1"], ("--window", "x0 < x1")),
    ],
)
def test_cli_fit_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path, make: str, args: list[str], words: tuple[str, ...]
) -> None:
    paths = {
        "flat": lambda: _write(tmp_path / "flat.png", np.full((90, 90), 7, np.uint8), oiio.UINT8),
        "tiny": lambda: _write(
            tmp_path / "tiny.png",
            (np.arange(40 * 40) % 5).reshape(40, 40).astype(np.uint8),
            oiio.UINT8,
        ),
        "text": lambda: (tmp_path / "notes.png").write_text("hello") and tmp_path / "notes.png",
        "missing": lambda: tmp_path / "missing.png",
        "good": lambda: _exemplar_png(tmp_path / "good.png", bits=8),
    }
    image = paths[make]()
    output = tmp_path / "new" / "spec.json"
    result = CliRunner().invoke(app, ["fit", str(image), "-o", str(output), *args])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not output.exists() and not output.parent.exists()


def test_exemplar_passed_to_fit_is_used_as_is() -> None:
    noise = _noise(size=128)
    exemplar = load_exemplar(noise, window=[0, 0, 0.5, 0.5])
    assert isinstance(exemplar, Exemplar)
    result = fit(exemplar, regions=2)
    assert result.exemplar is exemplar and result.spec.view.window == (0.0, 0.0, 0.5, 0.5)
    assert len(result.spec.regions) <= 2
    assert math.isfinite(result.fidelity) and 0 <= result.fidelity <= 1


# --------------------------------------------------------------------------------------------
# An asymmetric exemplar drawn without the renderer; the fidelity of the spec as written


def _slanted_stripes(path: Path, degrees: float = 30.0) -> Path:
    """A 16-bit photo-like exemplar (256 x 192) made here, not by the renderer: stripes whose
    wave vector is at ``degrees`` counter-clockwise from +x in the contract's frame (x to
    the right, y up, row 0 at the top), at 24 cycles per unit, with a little grain. Mirrored
    (x or y flipped) its stripes run at ``-degrees``: the picture is not symmetric."""
    height, width = 192, 256
    rows, columns = np.mgrid[0:height, 0:width].astype(np.float64)
    x = (columns + 0.5) / width  # default window: the longer side is one unit
    y = (height - rows - 0.5) / width
    angle = math.radians(degrees)
    wave = np.sin(2 * math.pi * 24.0 * (x * math.cos(angle) + y * math.sin(angle)))
    grain = np.random.default_rng(7).normal(0.0, 0.15, wave.shape)
    unit = np.clip(0.5 + 0.3 * wave + grain * 0.3, 0.0, 1.0)
    return _write(path, np.round(unit * 65535).astype(np.uint16), oiio.UINT16)


def test_fit_of_an_asymmetric_exemplar_has_its_orientation_and_honest_fidelity(
    tmp_path: Path,
) -> None:
    """Stripes at 30 degrees fit to a region centred on 30 degrees (mod 180), not on the
    mirror image's 150; and the fidelity ``fit`` reports (and writes into the description)
    is that of the spec it writes: recomputed from the written file, with its rounded
    values, against the exemplar's spectrum, to 1e-12."""
    from designer.spec import save_spec

    image = _slanted_stripes(tmp_path / "stripes.png")
    result = fit(image, regions=2)
    output = tmp_path / "fitted.json"
    save_spec(result.spec, output)  # what ``gabor-designer fit -o`` writes
    spec = load_spec(output)
    assert spec == result.spec
    strongest = max(spec.regions, key=lambda region: region.weight)
    assert _angle(_centre(strongest.orientation), 30.0) < 4.0, strongest
    assert 20 < _mean_frequency(strongest.frequency) < 28, strongest

    exemplar = load_exemplar(image)
    segment = segment_for(exemplar.shape)
    _, _, measured = measured_spectrum(exemplar.grey, exemplar.spacing, segment)
    _, _, written = expected_welch_spectrum(spec, (segment, segment), exemplar.spacing)
    recomputed = fidelity(measured, written)
    assert abs(result.fidelity - recomputed) < 1e-12, (result.fidelity, recomputed)
    assert f"spectrum TV distance {recomputed:.3f}" in spec.description
