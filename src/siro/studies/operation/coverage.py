"""Which parts of the inner wall the air jet cleans: the unrolled-wall map and its missed regions.

The tool turns about the bottom platform's axis; its nozzle, ``jet_standoff`` from
the wall, blows horizontally with a fan of full angle ``jet_spread`` in the
vertical plane that cleans up to ``jet_reach`` from the nozzle. A wall point at
horizontal distance ``dr`` beyond the nozzle and height ``dz`` above it is
cleaned when::

    dr > 0,   |dz| <= dr tan(spread / 2),   dr^2 + dz^2 <= reach^2

which on the cylinder is a band of half-height
``h = min(standoff tan(spread / 2), sqrt(reach^2 - standoff^2))``. The jet turns with
the nozzle, so each ray lies in the vertical plane of its azimuth; an arm pressed on
the wall in that plane hides the wall points whose ray crosses it (the arm's line
from hinge to pad is crossed when the ray's height minus the arm's changes sign
between the nozzle and the wall), and its pad covers the wall under it. Both
platforms' arms are pressed at every stop.

The wall is a grid of azimuth x height cells, the cylinder above ``z = 0`` and the
hopper cone below it, each cell weighted by its area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.description.silo import Silo
from siro.studies.operation.layout import Layout

#: The classes of a wall cell in :attr:`Coverage.classes`, in order.
CLASSES: tuple[str, ...] = ("cleaned by the first pass", "cleaned by a fill pass", "between bands",
                            "behind the arm pads", "near the roof", "near the bottom", "hopper cone")
_FIRST, _FILL, _BETWEEN, _PADS, _ROOF, _BOTTOM, _HOPPER = range(len(CLASSES))


@dataclass(frozen=True)
class WallGrid:
    """The inner wall as azimuth x height cells.

    Attributes
    ----------
    azimuth : ndarray, shape (n_phi,)
        Cell centres, rad in [0, 2 pi).
    height : ndarray, shape (n_z,)
        Cell centres, m; below 0 on the hopper cone.
    radius : ndarray, shape (n_z,)
        The wall's distance from the axis at each height, m.
    area : ndarray, shape (n_z,)
        Area of one cell at each height, m^2 (the cone's along its slant).
    """

    azimuth: np.ndarray
    height: np.ndarray
    radius: np.ndarray
    area: np.ndarray


def wall_grid(silo: Silo, *, azimuth_cells: int = 720, height_cell: float = 0.02) -> WallGrid:
    """The grid of ``silo``'s inner wall, from the hopper's outlet to the roof.

    Parameters
    ----------
    silo : Silo
    azimuth_cells : int
        Cells around the circumference.
    height_cell : float
        Cell height, m (rounded so that whole cells fill the wall).
    """
    d_phi = 2.0 * math.pi / azimuth_cells
    azimuth = (np.arange(azimuth_cells) + 0.5) * d_phi
    spans = [(0.0, silo.cylinder.height, 1.0)]
    if silo.hopper is not None:  # a cell of the cone is longer along its slant than it is high
        spans.insert(0, (-silo.hopper_depth, 0.0, 1.0 / math.sin(silo.hopper.angle)))
    heights, lengths = [], []
    for bottom, top, slant in spans:
        count = max(1, round((top - bottom) / height_cell))
        dz = (top - bottom) / count
        heights.append(bottom + (np.arange(count) + 0.5) * dz)
        lengths.append(np.full(count, dz * slant))
    height = np.concatenate(heights)
    radius = silo.wall_radius(height)
    return WallGrid(azimuth=azimuth, height=height, radius=radius, area=radius * d_phi * np.concatenate(lengths))


def band_half_height(standoff: float, reach: float, spread: float) -> float:
    """Half-height of the band the jet cleans on a vertical wall ``standoff`` away, m (0 if out of reach)."""
    if standoff >= reach:
        return 0.0
    return min(standoff * math.tan(spread / 2.0), math.sqrt(reach**2 - standoff**2))


def jet_band(grid: WallGrid, nozzle_height: float, nozzle_radius: float, reach: float,
             spread: float) -> np.ndarray:
    """Heights of ``grid`` the jet cleans from a nozzle at ``nozzle_radius``, ``nozzle_height`` (m).

    Returns
    -------
    ndarray of bool, shape (n_z,)
    """
    dr = grid.radius - nozzle_radius
    dz = grid.height - nozzle_height
    return (dr > 0.0) & (np.abs(dz) <= dr * math.tan(spread / 2.0)) & (dr**2 + dz**2 <= reach**2)


@dataclass(frozen=True)
class PressedArm:
    """An arm pressed on the cylinder: hinge to pad in its azimuth's vertical plane.

    Attributes
    ----------
    azimuth : float
        rad.
    hinge_radius, hinge_height : float
        m.
    pad_height : float
        Height of the pad's centre on the wall, m.
    """

    azimuth: float
    hinge_radius: float
    hinge_height: float
    pad_height: float


def hidden(grid: WallGrid, arms: list[PressedArm], nozzle_height: float, nozzle_radius: float, *,
           pad_width: float, pad_height: float, thickness: float, wall_radius: float) -> np.ndarray:
    """Cells the pressed ``arms`` hide from the nozzle or cover with their pads.

    Parameters
    ----------
    grid : WallGrid
    arms : list of PressedArm
    nozzle_height, nozzle_radius : float
        m.
    pad_width, pad_height : float
        The pads, m.
    thickness : float
        Radius of an arm's cross-section, m.
    wall_radius : float
        The cylinder's radius, where the pads press, m.

    Returns
    -------
    ndarray of bool, shape (n_z, n_phi)
    """
    mask = np.zeros((grid.height.size, grid.azimuth.size), dtype=bool)
    for arm in arms:
        offset = np.angle(np.exp(1j * (grid.azimuth - arm.azimuth)))
        near = max(nozzle_radius, arm.hinge_radius)
        slope = (arm.pad_height - arm.hinge_height) / (wall_radius - arm.hinge_radius)
        far = grid.radius
        # ray minus arm at the near end (where both exist) and at the wall; only where far > near
        with np.errstate(divide="ignore", invalid="ignore"):
            along = (near - nozzle_radius) / (far - nozzle_radius)
        ray_near = nozzle_height + along * (grid.height - nozzle_height)
        gap_near = ray_near - (arm.hinge_height + slope * (near - arm.hinge_radius))
        gap_far = grid.height - (arm.hinge_height + slope * (far - arm.hinge_radius))
        crossed = (far > near) & (gap_near * gap_far <= 0.0)
        under_pad = np.abs(grid.height - arm.pad_height) <= pad_height / 2.0
        # the arm's half-width seen from where the ray first meets it (the whole half-plane at the axis)
        seen = thickness / near if near > 0.0 else math.pi
        sector = np.abs(offset) <= max(pad_width / (2.0 * wall_radius), seen)
        pad_sector = np.abs(offset) <= pad_width / (2.0 * wall_radius)
        mask |= (crossed[:, None] & sector[None, :]) | (under_pad[:, None] & pad_sector[None, :])
    return mask


@dataclass(frozen=True)
class Coverage:
    """The wall cleaned by all passes, and what was missed.

    Attributes
    ----------
    grid : WallGrid
    classes : ndarray of int, shape (n_z, n_phi)
        Index into :data:`CLASSES` of each cell.
    band_half_height : float
        Of the jet on the cylinder, m.
    stops : tuple of tuple of float
        Top platform heights of each pass's stops, m.
    first_pass_missed : dict of str to float
        Area the first pass leaves in each missed class, m^2.
    """

    grid: WallGrid
    classes: np.ndarray
    band_half_height: float
    stops: tuple[tuple[float, ...], ...]
    first_pass_missed: dict[str, float]

    @property
    def total_area(self) -> float:
        """The wall's area, m^2."""
        return float(self.grid.area.sum() * self.grid.azimuth.size)

    def area(self, name: str) -> float:
        """Area of the cells of class ``name`` after every pass, m^2."""
        weights = np.broadcast_to(self.grid.area[:, None], self.classes.shape)
        return float(weights[self.classes == CLASSES.index(name)].sum())

    @property
    def fraction(self) -> float:
        """Share of the wall's area cleaned by all passes."""
        return (self.area(CLASSES[_FIRST]) + self.area(CLASSES[_FILL])) / self.total_area

    @property
    def first_pass_fraction(self) -> float:
        """Share of the wall's area cleaned by the first pass."""
        return 1.0 - sum(self.first_pass_missed.values()) / self.total_area


def stop_cleans(grid: WallGrid, layout: Layout, silo: Silo, top_height: float, contact_angle: float,
                ) -> tuple[np.ndarray, np.ndarray]:
    """What one stop cleans: the band's heights and the cells the arms leave clean within it.

    Parameters
    ----------
    grid, layout, silo
    top_height : float
        Height of the top platform's hinges, m; the bottom platform is a step lower.
    contact_angle : float
        Arm angle on the wall, rad.

    Returns
    -------
    band : ndarray of bool, shape (n_z,)
        Heights in the jet's reach, arms ignored.
    cleaned : ndarray of bool, shape (n_z, n_phi)
    """
    op = layout.operation
    radius = silo.radius
    bottom = top_height - layout.step
    nozzle_height = bottom - layout.tool_below_hinge
    nozzle_radius = max(0.0, radius - op.jet_standoff)
    band = jet_band(grid, nozzle_height, nozzle_radius, op.jet_reach, op.jet_spread)
    pad_rise = (radius - layout.hinge_radius) / math.tan(contact_angle)
    arms = [PressedArm(azimuth, layout.hinge_radius, hinge, hinge + pad_rise)
            for hinge in (top_height, bottom) for azimuth in layout.arm_azimuths()]
    shade = hidden(grid, arms, nozzle_height, nozzle_radius, pad_width=op.pad_width, pad_height=op.pad_height,
                   thickness=layout.arm_thickness, wall_radius=radius)
    return band, band[:, None] & ~shade


def _classify_missed(grid: WallGrid, cleaned: np.ndarray, in_band: np.ndarray) -> np.ndarray:
    """The class of every cell not ``cleaned``, given the heights some band reaches (``in_band``).

    Cells that are cleaned keep a meaningless class; the caller overwrites them.
    """
    classes = np.full(cleaned.shape, _BETWEEN)
    reached = np.flatnonzero(in_band)
    height = grid.height[:, None]
    if reached.size:  # without any band there is no end to be near
        classes[(height > grid.height[reached[-1]]) & ~cleaned] = _ROOF
        classes[(height < grid.height[reached[0]]) & (height >= 0.0) & ~cleaned] = _BOTTOM
    classes[in_band[:, None] & ~cleaned] = _PADS
    classes[(height < 0.0) & ~cleaned] = _HOPPER
    return classes


def coverage(layout: Layout, silo: Silo, stops: list[list[float]], contact_angle: float,
             grid: WallGrid | None = None) -> Coverage:
    """The wall cleaned by the passes ``stops`` (top platform heights, m) and the regions missed.

    Parameters
    ----------
    layout, silo
    stops : list of list of float
        Each pass's stops; the first pass is the main one, the others fill.
    contact_angle : float
        rad.
    grid : WallGrid, optional
        :func:`wall_grid` of ``silo`` by default.

    Returns
    -------
    Coverage
    """
    grid = wall_grid(silo) if grid is None else grid
    shape = (grid.height.size, grid.azimuth.size)
    passes = stops or [[]]
    cleaned = np.zeros((len(passes), *shape), dtype=bool)
    in_band = np.zeros((len(passes), shape[0]), dtype=bool)
    for j, heights in enumerate(passes):
        for top_height in heights:
            band, clean = stop_cleans(grid, layout, silo, top_height, contact_angle)
            in_band[j] |= band
            cleaned[j] |= clean
    weights = np.broadcast_to(grid.area[:, None], shape)
    first_classes = _classify_missed(grid, cleaned[0], in_band[0])
    first_missed = {name: float(weights[(first_classes == k) & ~cleaned[0]].sum())
                    for k, name in enumerate(CLASSES) if k >= _BETWEEN}
    anywhere = cleaned.any(axis=0)
    classes = _classify_missed(grid, anywhere, in_band.any(axis=0))
    classes[anywhere] = _FILL
    classes[cleaned[0]] = _FIRST
    op = layout.operation
    return Coverage(grid=grid, classes=classes,
                    band_half_height=band_half_height(op.jet_standoff, op.jet_reach, op.jet_spread),
                    stops=tuple(tuple(s) for s in stops), first_pass_missed=first_missed)
