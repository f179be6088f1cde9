"""Headless offscreen rendering of scenes with strokes and curves drawn into the 3D scene.

MuJoCo renders (EGL or OSMesa, chosen by `scenes` before mujoco loads); overlays are added
to MuJoCo's own scene as tubes, so they are depth-tested against the character like any
geom. PNG writing and contact sheets use Pillow.
"""

from __future__ import annotations

import io
import itertools
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from scenes import Scene, ensure_headless_context, missing_backend_message
from squidgets3d.atomic_write import atomic_write_bytes
from squidgets3d.errors import InputError, SquidgetsError

logger = logging.getLogger(__name__)

# The paper's colours (RGB 0-255) for each kind of curve and for strokes.
COLOURS: dict[str, tuple[int, int, int]] = {
    "abstraction": (103, 162, 200),
    "rig": (91, 83, 197),
    "bookmark": (171, 88, 198),
    "stroke": (234, 133, 0),
    "selected": (220, 38, 127),
}
_MAX_OVERLAY_GEOMS = 20000


class RenderError(SquidgetsError):
    """Rendering is not possible here (no GL backend) or was asked something impossible."""


@dataclass(frozen=True)
class CameraSpec:
    """A free camera: looks at `lookat` [m] from `distance` [m], azimuth/elevation [deg]."""

    lookat: tuple[float, float, float]
    distance: float
    azimuth: float = 150.0
    elevation: float = -15.0

    def __post_init__(self) -> None:
        values = [*self.lookat, self.distance, self.azimuth, self.elevation]
        if len(self.lookat) != 3 or not all(math.isfinite(v) for v in values):
            raise InputError(f"camera: expected finite lookat (3), distance, angles; got {self}")
        if self.distance <= 0:
            raise InputError(f"camera: distance must be positive, got {self.distance}")

    @property
    def eye(self) -> np.ndarray:
        """(3,) [m] where the camera is: `distance` back from `lookat` along its view."""
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        eye: np.ndarray = np.asarray(self.lookat, dtype=float) - self.distance * forward
        return eye


def camera_looking_from(eye: npt.ArrayLike, lookat: npt.ArrayLike) -> CameraSpec:
    """The free camera at `eye` [m] looking at `lookat` [m] (world frame, z up)."""
    eye_v, target = np.asarray(eye, dtype=float), np.asarray(lookat, dtype=float)
    forward = target - eye_v
    distance = float(np.linalg.norm(forward))
    if distance < 1e-6:
        raise InputError("camera: eye and lookat coincide")
    azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    elevation = math.degrees(math.asin(np.clip(forward[2] / distance, -1.0, 1.0)))
    x, y, z = (float(v) for v in target)
    return CameraSpec((x, y, z), distance, azimuth, elevation)


@dataclass(frozen=True, eq=False)
class Overlay:
    """A polyline drawn as a tube: points (n, 3) [m] world, colour RGB 0-255, width [m]."""

    points: np.ndarray
    rgb: tuple[int, int, int] = COLOURS["stroke"]
    width: float = 0.008
    closed: bool = False
    alpha: float = 1.0
    dots: bool = False  # draw a sphere at every point as well (for clicks and short strokes)
    on_top: bool = True  # drawn over the scene (not hidden by the body it lies on or in)
    layer: int = 0  # on-top overlays of a higher layer are painted over lower ones

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
            raise InputError(f"overlay: points must be finite (n, 3), got shape {pts.shape}")
        object.__setattr__(self, "points", pts)


def default_camera(scene: Scene) -> CameraSpec:
    """Frame everything that moves (character and props on free joints), from the front-left."""
    m, d = scene.model, scene.data
    moving = np.flatnonzero(m.body_weldid[m.geom_bodyid] != 0)
    if moving.size == 0:
        moving = np.arange(m.ngeom)
    centres = d.geom_xpos[moving]
    radius = np.where(m.geom_rbound[moving] > 0, m.geom_rbound[moving], 0.05)
    lo, hi = (centres - radius[:, None]).min(0), (centres + radius[:, None]).max(0)
    centre, extent = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    fovy = math.radians(45.0)
    distance = 1.15 * extent / math.tan(fovy / 2)
    x, y, z = (float(v) for v in centre)
    return CameraSpec(
        (x, y, z),
        distance,
        float(m.vis.global_.azimuth),
        float(m.vis.global_.elevation),
    )


# MuJoCo renders geom groups 0-2 by default (mjvOption.geomgroup); 3-5 are hidden.
_SHOWN_GROUPS = 3
FRAME_MARGIN = 0.06  # share of the image kept free at each edge by `framing_camera`


def scene_geoms(model: mujoco.MjModel) -> np.ndarray:
    """(g,) indices of the geoms a picture of the scene must show whole: the character's and
    the props' (every visible geom not on the world body; planes and height fields excluded).
    Falls back to every visible finite geom when all of them sit on the world body."""
    visible = (model.geom_group < _SHOWN_GROUPS) & (model.geom_rgba[:, 3] > 0)
    bounded = ~np.isin(model.geom_type, (mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_HFIELD))
    chosen = np.flatnonzero(visible & bounded & (model.geom_bodyid != 0))
    return chosen if chosen.size else np.flatnonzero(visible & bounded)


_BOX_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))  # (8, 3)


def geom_box_corners(
    model: mujoco.MjModel, data: mujoco.MjData, geoms: npt.ArrayLike
) -> np.ndarray:
    """(8 g, 3) [m] world corners of each geom's bounding box at `data`'s pose (MuJoCo's
    `geom_aabb`: centre and half sizes in the geom's frame; positions from `mj_kinematics`)."""
    index = np.asarray(geoms, dtype=int).reshape(-1)
    aabb = model.geom_aabb[index]  # (g, 6): centre (3), half sizes (3)
    local = aabb[:, None, :3] + _BOX_SIGNS[None] * aabb[:, None, 3:]  # (g, 8, 3)
    rot = data.geom_xmat[index].reshape(-1, 3, 3)
    world = np.einsum("gij,gkj->gki", rot, local) + data.geom_xpos[index][:, None, :]
    corners: np.ndarray = world.reshape(-1, 3)
    return corners


def camera_framing(
    points: npt.ArrayLike,
    *,
    azimuth: float,
    elevation: float,
    fovy: float = 45.0,
    aspect: float = 4 / 3,
    margin: float = FRAME_MARGIN,
    near: float = 0.0,
) -> CameraSpec:
    """The free camera looking from `azimuth`/`elevation` [deg] that shows every point
    (n, 3) [m] inside the image, centred, with `margin` of the image free at the tightest
    edge. `fovy` [deg] is the vertical field of view, `aspect` width / height (MuJoCo's free
    camera: `vis.global.fovy`, the horizontal extent from the viewport's aspect); every
    point stays at least twice `near` [m] (the near clipping plane) in front of the eye."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if pts.shape[0] == 0 or not np.all(np.isfinite(pts)):
        raise InputError("camera_framing: expected finite points (n, 3), n >= 1")
    az, el = math.radians(azimuth), math.radians(elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= max(float(np.linalg.norm(right)), 1e-12)  # straight up or down: any right will do
    up = np.cross(right, forward)
    half_y = math.tan(math.radians(fovy) / 2) * (1.0 - margin)
    half_x = half_y * aspect
    closest = max(2.0 * near, 0.05 * float(np.linalg.norm(np.ptp(pts, axis=0))))

    def fitted(centre: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """The smallest distance from `centre` that keeps every point inside, and the
        points' camera coordinates."""
        rel = pts - centre
        x, y, z = rel @ right, rel @ up, rel @ forward
        distance = max(
            float(np.max(np.abs(x) / half_x - z)),
            float(np.max(np.abs(y) / half_y - z)),
            float(np.max(closest - z)),  # every point in front of the near plane
        )
        return distance, x, y, z

    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    for _ in range(8):  # shift the look-at point until the projected extent is centred
        distance, x, y, z = fitted(centre)
        u, v = x / (distance + z), y / (distance + z)
        du, dv = 0.5 * (u.max() + u.min()), 0.5 * (v.max() + v.min())
        if abs(du) < 1e-4 * half_x and abs(dv) < 1e-4 * half_y:
            break
        centre = centre + distance * (du * right + dv * up)
    distance = fitted(centre)[0]  # the fit at the final look-at point
    cx, cy, cz = (float(c) for c in centre)
    return CameraSpec(
        (cx, cy, cz),
        max(distance, 1e-3),
        float(azimuth),
        float(elevation),
    )


def framing_camera(
    scene: Scene,
    poses: Sequence[npt.ArrayLike],
    *,
    size: tuple[int, int] = (1280, 960),
    geoms: npt.ArrayLike | None = None,
    extra_points: Sequence[npt.ArrayLike] = (),
    margin: float = FRAME_MARGIN,
    azimuth: float | None = None,
    elevation: float | None = None,
) -> CameraSpec:
    """One free camera showing whole, at every pose in `poses` (each (nq,)), the bounding
    boxes of `geoms` (default `scene_geoms`: the character and its props) and any
    `extra_points` ((n, 3) [m] each: strokes, curves), in an image of `size` (width,
    height) [px], looking from `azimuth`/`elevation` [deg] (default: the model's
    `visual/global` ones). The scene's pose is restored afterwards."""
    m = scene.model
    index = scene_geoms(m) if geoms is None else np.asarray(geoms, dtype=int).reshape(-1)
    saved = scene.qpos
    shown = [np.asarray(p, dtype=float).reshape(-1, 3) for p in extra_points]
    try:
        for q in poses:
            scene.set_qpos(q)
            if index.size:
                shown.append(geom_box_corners(m, scene.data, index))
    finally:
        scene.set_qpos(saved)
    if not any(p.shape[0] for p in shown):
        raise InputError("framing_camera: nothing to frame (no geoms, poses or points)")
    return camera_framing(
        np.vstack(shown),
        azimuth=float(m.vis.global_.azimuth if azimuth is None else azimuth),
        elevation=float(m.vis.global_.elevation if elevation is None else elevation),
        fovy=float(m.vis.global_.fovy),
        aspect=size[0] / size[1],
        margin=margin,
        near=float(m.vis.map.znear * m.stat.extent),
    )


@dataclass
class SceneRenderer:
    """An offscreen renderer for one model and image size; reuse it across frames."""

    model: mujoco.MjModel
    width: int = 1280
    height: int = 960
    _renderer: mujoco.Renderer = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16 or self.width > 8192 or self.height > 8192:
            raise InputError(f"size: expected 16..8192 pixels each, got {self.width}x{self.height}")
        glob = self.model.vis.global_
        glob.offwidth = max(int(glob.offwidth), self.width)
        glob.offheight = max(int(glob.offheight), self.height)
        ensure_headless_context()
        try:
            self._renderer = mujoco.Renderer(
                self.model, self.height, self.width, max_geom=_MAX_OVERLAY_GEOMS
            )
        except Exception as exc:  # MuJoCo raises FatalError/RuntimeError without a GL context
            raise RenderError(f"{missing_backend_message()} ({exc})") from exc

    def render(
        self,
        data: mujoco.MjData,
        camera: str | CameraSpec,
        overlays: Sequence[Overlay] = (),
    ) -> np.ndarray:
        """(height, width, 3) uint8 image of `data`'s pose from `camera` with overlays."""
        self._update(data, camera)
        scn = self._renderer.scene
        for overlay in overlays:
            if not overlay.on_top:
                add_overlay_tubes(scn, overlay)
        image: np.ndarray = self._renderer.render().copy()
        on_top = [o for o in overlays if o.on_top]
        for layer in sorted({o.layer for o in on_top}):
            # One pass per layer with only its overlays, rendered as segmentation (each tube
            # tagged with its overlay's index) and painted in its exact, unlit colour: the
            # paper's colours read true whatever the scene's lights.
            group = [o for o in on_top if o.layer == layer]
            scn.ngeom = 0
            for index, overlay in enumerate(group):
                add_overlay_tubes(scn, overlay, tag=index)
            self._renderer.enable_segmentation_rendering()
            try:
                seg = self._renderer.render()
            finally:
                self._renderer.disable_segmentation_rendering()
            covered = seg[..., 0] >= 0
            palette = np.array([o.rgb for o in group], dtype=np.uint8)
            image[covered] = palette[seg[..., 0][covered]]
        return image

    def geom_ids(self, data: mujoco.MjData, camera: str | CameraSpec) -> np.ndarray:
        """(height, width) int: the geom seen at each pixel of `data`'s pose from `camera`
        (MuJoCo's segmentation rendering), -1 where no geom is (sky, overlays)."""
        self._update(data, camera)
        self._renderer.enable_segmentation_rendering()
        try:
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        is_geom = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
        return np.where(is_geom, seg[..., 0], -1).astype(int)

    def _update(self, data: mujoco.MjData, camera: str | CameraSpec) -> None:
        """MuJoCo's scene of `data` from `camera` (a model camera's name or a free one)."""
        if isinstance(camera, str):
            cam_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if cam_id < 0:
                names = [
                    mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_CAMERA, i)
                    for i in range(self.model.ncam)
                ]
                raise InputError(f"camera: unknown camera {camera!r}; known: {names}")
            self._renderer.update_scene(data, camera=cam_id)
        else:
            free = mujoco.MjvCamera()
            free.type = mujoco.mjtCamera.mjCAMERA_FREE
            free.lookat[:] = camera.lookat
            free.distance, free.azimuth, free.elevation = (
                camera.distance,
                camera.azimuth,
                camera.elevation,
            )
            self._renderer.update_scene(data, camera=free)

    def close(self) -> None:
        self._renderer.close()


def add_overlay_tubes(scn: mujoco.MjvScene, overlay: Overlay, tag: int = -1) -> None:
    """Add the overlay's tubes (and end dots) to the scene; `tag` becomes their objid."""
    pts = overlay.points
    if overlay.closed and len(pts) > 2:
        pts = np.vstack([pts, pts[:1]])
    rgba = np.array([*(c / 255.0 for c in overlay.rgb), overlay.alpha], dtype=np.float32)
    radius = overlay.width / 2
    segments = list(itertools.pairwise(pts))
    spheres = list(pts) if (overlay.dots or len(pts) == 1) else [pts[0], pts[-1]]
    if scn.ngeom + len(segments) + len(spheres) > scn.maxgeom:
        logger.warning("overlay dropped: the scene holds at most %d geoms", scn.maxgeom)
        return
    identity = np.eye(3).ravel()
    for a, b in segments:
        if np.linalg.norm(b - a) < 1e-9:
            continue
        geom = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3),
                            identity, rgba)  # fmt: skip
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, a, b)
        _flat(geom, tag, scn.ngeom)
        scn.ngeom += 1
    size = np.array([radius * (2.2 if overlay.dots or len(pts) == 1 else 1.0), 0, 0])
    for p in spheres:
        geom = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_SPHERE, size, p, identity, rgba)
        _flat(geom, tag, scn.ngeom)
        scn.ngeom += 1


def _flat(geom: mujoco.MjvGeom, tag: int, slot: int) -> None:
    """Mostly self-lit, no highlights; tagged for the segmentation pass."""
    geom.emission, geom.specular, geom.shininess = 0.3, 0.0, 0.0
    geom.objtype, geom.objid, geom.segid = int(mujoco.mjtObj.mjOBJ_UNKNOWN), tag, slot


_CACHE: dict[tuple[int, int, int], SceneRenderer] = {}


def render_image(
    scene: Scene,
    *,
    camera: str | CameraSpec | None = None,
    size: tuple[int, int] = (1280, 960),
    overlays: Sequence[Overlay] = (),
) -> np.ndarray:
    """Render the scene's current pose: (h, w, 3) uint8. `size` is (width, height)."""
    renderer = _renderer_for(scene, size)
    return renderer.render(scene.data, camera if camera is not None else default_camera(scene),
                           overlays)  # fmt: skip


def render_geom_ids(
    scene: Scene, *, camera: str | CameraSpec | None = None, size: tuple[int, int] = (1280, 960)
) -> np.ndarray:
    """(h, w) int: the geom seen at each pixel of the scene's current pose, -1 where none is
    (`SceneRenderer.geom_ids`); `camera` and `size` as for `render_image`."""
    renderer = _renderer_for(scene, size)
    return renderer.geom_ids(scene.data, camera if camera is not None else default_camera(scene))


def _renderer_for(scene: Scene, size: tuple[int, int]) -> SceneRenderer:
    key = (id(scene.model), int(size[0]), int(size[1]))
    renderer = _CACHE.get(key)
    if renderer is None or renderer.model is not scene.model:
        renderer = _CACHE[key] = SceneRenderer(scene.model, int(size[0]), int(size[1]))
    return renderer


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an (h, w, 3) uint8 image as PNG, atomically (`atomic_write`: a crash leaves the
    old file or the new one), creating the folder; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format="PNG")
    atomic_write_bytes(path, buffer.getvalue())
    return path


def contact_sheet(
    images: Sequence[np.ndarray], labels: Sequence[str] = (), columns: int = 3
) -> np.ndarray:
    """Tile images (all the same size) into one, each with its label in the corner."""
    if not images:
        raise InputError("contact_sheet: no images")
    h, w = images[0].shape[:2]
    rows = math.ceil(len(images) / columns)
    sheet = Image.new("RGB", (w * min(columns, len(images)), h * rows), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    font = _label_font(max(11, min(18, h // 24)))
    for i, image in enumerate(images):
        x, y = (i % columns) * w, (i // columns) * h
        sheet.paste(Image.fromarray(image), (x, y))
        if i < len(labels):
            left, top, right, bottom = draw.textbbox((x + 12, y + 12), labels[i], font=font)
            draw.rectangle((left - 5, top - 4, right + 5, bottom + 4), fill=(0, 0, 0))
            draw.text((x + 12, y + 12), labels[i], fill=(255, 255, 255), font=font)
    return np.asarray(sheet)


def _label_font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    """Pillow's own font at `size` px (its bitmap font where Pillow has no FreeType)."""
    try:
        return ImageFont.load_default(size=size)
    except (OSError, ImportError):
        return ImageFont.load_default()
