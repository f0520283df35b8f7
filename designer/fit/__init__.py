r"""Noise by example: fit a spec (regions, bandwidth, colormap) to an exemplar image.

After Gabor Noise by Example (Galerne, Lagae, Lefebvre, Drettakis, SIGGRAPH 2012), which
estimates an exemplar's power spectrum and fits it with a sparse non-negative sum of Gabor
kernels; here the fit lands in the spec's own vocabulary, at most 16 editable annular-sector
regions and one bandwidth, so the result is a starting design to keep editing.

Method (``docs/ALGORITHM.md``, "Noise by example", has the derivations)
----------------------------------------------------------------------
1. **Exemplar** (:func:`load_exemplar`). Read through OpenImageIO (8/16-bit or float, grey or
   colour; alpha is dropped), resampled (anti-aliased) so that its longer side is at most
   ``size`` pixels. Its colours' first principal component (oriented to increase with the
   luminance; for a grey image the grey level itself) is the greyscale image the noise must
   imitate; a least-squares quadratic trend (illumination) is removed from it.
2. **Spectrum.** :func:`designer.spectrum.measured_spectrum` (Welch, Hann, half overlap) with
   square segments of :func:`segment_for` pixels (at most 128), normalised to sum 1.
3. **Model.** The expected Welch estimate of an annular sector region is linear in its weight,
   and for a fixed bandwidth ``a`` it is the region's analytic spectrum convolved with the
   Hann window's spectral kernel and aliased (the exact expectation of
   :func:`designer.spectrum.expected_welch_spectrum` except the 3 x 3 bins around DC that the
   per-segment mean removal changes, which the fit leaves out). It is evaluated as a sum over
   quadrature nodes of one tabulated 1-D kernel per axis (:class:`SectorModel`).
4. **Sparse non-negative fit over candidate sectors.** For each of four bandwidths, the
   frequency plane (up to the radius holding 99 % of the power) is cut into a polar grid of
   cells (at most 20 radial x 18 angular, 10 degrees); every grid-aligned sector (a run of
   rings times an arc of cells, full turns included) is a candidate. A non-negative
   orthogonal matching pursuit adds the candidate that best reduces the (weighted)
   least-squares residual, re-solving all weights by NNLS (:func:`scipy.optimize.nnls`),
   until ``regions`` are chosen or a new one gains less than 3 %; each region is then
   exchanged once for the best candidate given the others. Inner products come from prefix
   sums of the cells' Gram matrix, so all ~70 000 candidates are scored in one pass. This
   coarse stage uses a Welch spectrum with half the segment side.
5. **Refinement.** The two best bandwidths' designs are refined continuously (region
   bounds, weights and ``a`` together) by :func:`scipy.optimize.least_squares` on the square
   roots of the spectra (a Hellinger-type distance: it weighs the blobs' flanks, which carry
   the bandwidth, more than a linear fit does, and it tracks the TV distance that is
   reported), with analytic derivatives for the bounds (boundary arcs and rays). The better
   one is kept.
6. **Merge neighbours, simplify.** Pairs of regions that touch in (F, theta) are merged into
   their bounding sector and refitted while that costs less than 2 % of the objective, and
   always while there are more than ``regions``; a sector spanning >= 170 degrees becomes
   isotropic; regions below 1 % of the weight are dropped; a side narrower than 2.5 kernel
   widths becomes a single frequency or direction where that costs less than 2 %.
7. **Colormap** (:func:`exemplar_colormap`): the noise is shown as ``colormap(0.5 + n / 6)``
   with ``n`` about standard normal, so the stop at position ``u`` gets the mean colour of the
   exemplar's pixels ranked (along the principal component) near the normal quantile
   ``Phi(6 (u - 0.5))``: the design's colours then follow the exemplar's distribution.
8. **Quality.** The total-variation distance (:func:`designer.spectrum.fidelity`) between the
   exemplar's Welch spectrum and the fitted spec's expected Welch spectrum, beside the same
   for the best single isotropic band (fitted the same way) as a baseline.

Modules
-------
:mod:`~designer.fit.exemplar` (reading the exemplar, its window and segment; step 1-2),
:mod:`~designer.fit.model` (the spectral model of sectors, the target; step 3),
:mod:`~designer.fit.pursuit` (candidate grid and matching pursuit; step 4),
:mod:`~designer.fit.refine` (refinement, merging, simplifying; steps 5-6),
:mod:`~designer.fit.colormap` (step 7) and :mod:`~designer.fit.fitting` (:func:`fit`, the
result and the spec it writes; step 8). ``designer.fit`` is this package when imported
(``from designer.fit import FitResult``) and the function :func:`fit` as the attribute of
:mod:`designer` (``designer.fit(image)``).

The package imports no GL and no GUI (layer 3, like :mod:`designer.spectrum`).
"""

from __future__ import annotations

from .colormap import COLORMAP_STOPS, exemplar_colormap
from .exemplar import (
    DEFAULT_SIZE,
    MAX_SEGMENT,
    MAX_SIZE,
    MIN_SIDE,
    Exemplar,
    FitError,
    load_exemplar,
    segment_for,
)
from .exemplar import default_window as default_window  # for the tests and the GUI
from .fitting import DEFAULT_REGIONS, FitResult, fit
from .model import SectorModel
from .pursuit import ANGULAR_CELLS

__all__ = [
    "ANGULAR_CELLS",
    "COLORMAP_STOPS",
    "DEFAULT_REGIONS",
    "DEFAULT_SIZE",
    "MAX_SEGMENT",
    "MAX_SIZE",
    "MIN_SIDE",
    "Exemplar",
    "FitError",
    "FitResult",
    "SectorModel",
    "exemplar_colormap",
    "fit",
    "load_exemplar",
    "segment_for",
]
