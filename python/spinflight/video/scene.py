"""Realistic synthetic footage: the scene a phone or a high-speed camera actually sees.

Layers, back to front: a textured, unevenly lit wall or court (static); a striped metre stick
whose stripes flicker from frame to frame (mains-powered light beating with the frame rate);
arms (a forearm and a hand) that enter, move and leave; the ball, rendered as a shaded sphere
over a finite exposure (motion blur) by :func:`spinflight.video.synthetic.render_ball`. Then
sensor noise (read noise and shot noise), an optional lens (the ideal image is resampled through
Brown-Conrady distortion) and lossy compression (MJPEG in .avi, or any codec OpenCV writes).

The truth is kept in the ideal (undistorted) pixels of the scene's calibration: the centre of
the ball at the middle of each exposure, and whether it is visible (inside the frame, not in a
hand). :func:`toss_video` renders the hand toss in front of a metre stick that motivated the
tracker's design; :func:`chessboard_views` renders a chessboard through a lens for
``spinflight calibrate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from .detection import require_cv2
from .synthetic import BallTexture, render_ball, rotation_about, spinning

#: A white ball with a faint grey seam (BGR).
WHITE = np.array([236.0, 240.0, 242.0])
SKIN = np.array([118.0, 150.0, 205.0])


@dataclass(frozen=True)
class WhiteTexture:
    """A white ball (a practice or table-tennis ball): white with a faint seam line."""

    def __call__(self, p: np.ndarray) -> np.ndarray:
        colour = np.repeat(WHITE[None, :], len(p), axis=0)
        seam = np.abs(p[:, 2]) < 0.05
        colour[seam] = WHITE * 0.86
        return colour


def textured_background(width: int, height: int, seed: int = 1, base: Sequence[float] = (150.0, 170.0, 182.0)) -> np.ndarray:
    """A wall (float32 BGR): uneven light (a gradient and vignetting), texture at three scales,
    a darker skirting board and a door frame edge."""
    cv2 = require_cv2()
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    light = 0.78 + 0.30 * (xx / width) - 0.12 * (yy / height)
    r2 = ((xx - 0.45 * width) / width) ** 2 + ((yy - 0.4 * height) / height) ** 2
    light *= 1.0 - 0.45 * r2
    img = np.empty((height, width, 3), np.float32)
    img[:] = np.asarray(base, dtype=np.float32)
    tex = np.zeros((height, width), np.float32)
    for sigma, amp in ((1.0, 5.0), (6.0, 8.0), (30.0, 14.0)):
        n = rng.normal(0.0, 1.0, (height, width)).astype(np.float32)
        n = cv2.GaussianBlur(n, (0, 0), sigma)
        tex += amp * n / max(float(n.std()), 1e-6)
    img += tex[:, :, None]
    img *= light[:, :, None]
    skirting = int(0.9 * height)
    img[skirting:] = img[skirting:] * 0.55 + np.array([40.0, 50.0, 60.0], np.float32)
    door = int(0.93 * width)
    img[:, door : door + 6] *= 0.5
    return img


def court_scene_background(width: int, height: int, calibration: Any, seed: int = 1, net_x: float = 11.885,
                           net_height: float = 0.914) -> np.ndarray:
    """A tennis court seen side-on (float32 BGR): sky, a textured court below z = 0 and the net
    where it stands, ``net_x`` m from the origin and ``net_height`` m high at its centre (the
    rules' 0.914 m), seen edge-on as a dark band with its white tape on top."""
    cv2 = require_cv2()
    rng = np.random.default_rng(seed)
    img = np.empty((height, width, 3), np.float32)
    ground = calibration.world_to_pixel(np.array([[0.0, 0.0]]))[0]
    horizon = int(round(ground[1]))
    s = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None]
    img[:] = (np.array([238.0, 210.0, 172.0], np.float32) * (1 - s) + np.array([214.0, 186.0, 150.0], np.float32) * s)[:, None, :]
    img[max(horizon, 0):] = np.array([120.0, 112.0, 64.0], np.float32)
    tex = cv2.GaussianBlur(rng.normal(0, 1, (height, width)).astype(np.float32), (0, 0), 3.0)
    img += (6.0 * tex / max(float(tex.std()), 1e-6))[:, :, None]
    img[max(horizon, 0) : max(horizon + 3, 0)] = np.array([225.0, 225.0, 225.0], np.float32)
    foot = calibration.world_to_pixel(np.array([[net_x, 0.0], [net_x, net_height]]))
    u = int(round(foot[0, 0]))
    top = int(round(foot[1, 1]))
    if 0 <= u < width:
        img[top:horizon, max(u - 1, 0) : u + 2] = np.array([60.0, 60.0, 60.0], np.float32)
        img[max(top - 1, 0) : top + 1, max(u - 2, 0) : u + 3] = np.array([240.0, 240.0, 240.0], np.float32)
    img += rng.normal(0.0, 2.0, img.shape).astype(np.float32)
    return img


@dataclass(frozen=True)
class Stick:
    """A metre stick (or any striped bar) from pixel ``a`` to ``b``, ``width`` px wide, with
    ``bands`` alternating dark and light stripes whose brightness changes by up to ``flicker``
    (a fraction) from one frame to the next."""

    a: tuple[float, float]
    b: tuple[float, float]
    width: float = 12.0
    bands: int = 10
    flicker: float = 0.25

    def draw(self, cv2: Any, img: np.ndarray, gain: float) -> None:
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        d = b - a
        n = np.array([-d[1], d[0]]) / np.hypot(*d) * 0.5 * self.width
        for k in range(self.bands):
            p0, p1 = a + d * k / self.bands, a + d * (k + 1) / self.bands
            quad = np.array([p0 + n, p1 + n, p1 - n, p0 - n]) * 16
            colour = (np.array([225.0, 235.0, 240.0]) if k % 2 == 0 else np.array([40.0, 60.0, 200.0])) * gain
            cv2.fillPoly(img, [np.round(quad).astype(np.int32)], tuple(float(c) for c in colour), cv2.LINE_AA, 4)


@dataclass(frozen=True)
class Arm:
    """A forearm and hand: the hand follows keyframes ``(t, u, v)`` (linear in between), the
    elbow trails ``elbow`` px from it. Outside the keyframes' time span the arm is not drawn."""

    keys: tuple[tuple[float, float, float], ...]
    elbow: tuple[float, float] = (160.0, 170.0)
    width: float = 30.0
    hand: float = 17.0

    def hand_at(self, t: float) -> tuple[float, float] | None:
        k = np.asarray(self.keys, dtype=float)
        if t < k[0, 0] or t > k[-1, 0]:
            return None
        return float(np.interp(t, k[:, 0], k[:, 1])), float(np.interp(t, k[:, 0], k[:, 2]))

    def draw(self, cv2: Any, img: np.ndarray, t: float) -> None:
        h = self.hand_at(t)
        if h is None:
            return
        hand = np.asarray(h)
        elbow = hand + np.asarray(self.elbow)
        sh = 16
        p = lambda q: (int(round(q[0] * sh)), int(round(q[1] * sh)))  # noqa: E731
        cv2.line(img, p(hand), p(elbow), tuple(float(c) for c in SKIN * 0.92), int(self.width), cv2.LINE_AA, 4)
        cv2.circle(img, p(hand), int(self.hand * sh), tuple(float(c) for c in SKIN), -1, cv2.LINE_AA, 4)
        # Fingers: three short strokes, so the hand is not a disc.
        for ang in (-40.0, -15.0, 10.0):
            a = math.radians(ang - 90.0)
            tip = hand + 1.6 * self.hand * np.array([math.cos(a), math.sin(a)])
            cv2.line(img, p(hand), p(tip), tuple(float(c) for c in SKIN * 0.97), 7, cv2.LINE_AA, 4)

    def distance(self, t: float, point: np.ndarray) -> float:
        """Distance (px) from ``point`` to the arm's outline at time t (inf when absent)."""
        h = self.hand_at(t)
        if h is None:
            return math.inf
        hand = np.asarray(h)
        elbow = hand + np.asarray(self.elbow)
        d = elbow - hand
        s = float(np.clip(np.dot(point - hand, d) / np.dot(d, d), 0.0, 1.0))
        to_arm = float(np.hypot(*(point - (hand + s * d)))) - 0.5 * self.width
        return min(to_arm, float(np.hypot(*(point - hand))) - 1.6 * self.hand)


@dataclass(frozen=True)
class Bat:
    """A bat, racket handle or stick swung about its grip: a capsule ``width`` px wide from the
    grip ``pivot`` (u, v px) to ``length`` px along the direction ``angle`` (rad from image-up,
    clockwise), the angle keyframed by ``keys`` ``(t, angle)``; it is not drawn outside them. A
    fast swing is blurred: drawn at ``instants`` times over ``exposure`` s and averaged."""

    pivot: tuple[float, float]
    keys: tuple[tuple[float, float], ...]
    length: float = 60.0
    width: float = 9.0
    exposure: float = 0.0
    instants: int = 8
    colour: tuple[float, float, float] = (80.0, 140.0, 196.0)  # light wood (BGR)

    def _ends(self, t: float) -> tuple[np.ndarray, np.ndarray] | None:
        k = np.asarray(self.keys, dtype=float)
        if t < k[0, 0] or t > k[-1, 0]:
            return None
        a = float(np.interp(t, k[:, 0], k[:, 1]))
        grip = np.asarray(self.pivot, dtype=float)
        return grip, grip + self.length * np.array([math.sin(a), -math.cos(a)])

    def draw(self, cv2: Any, img: np.ndarray, t: float) -> None:
        n = self.instants if self.exposure > 0 else 1
        times = [t + ((i + 0.5) / n - 0.5) * self.exposure for i in range(n)]
        drawn = [(self._ends(s)) for s in times]
        if all(d is None for d in drawn):
            return
        acc = np.zeros_like(img)
        sh = 16
        for d in drawn:
            layer = img.copy()
            if d is not None:
                a, b = (tuple(int(round(c * sh)) for c in q) for q in d)
                cv2.line(layer, a, b, self.colour, int(round(self.width)), cv2.LINE_AA, 4)
            acc += layer
        img[:] = acc / n

    def distance(self, t: float, point: np.ndarray) -> float:
        """Distance (px) from ``point`` to the bat's outline at time t (inf when absent)."""
        d = self._ends(t)
        if d is None:
            return math.inf
        a, b = d
        s = float(np.clip(np.dot(point - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0))
        return float(np.hypot(*(point - (a + s * (b - a))))) - 0.5 * self.width


@dataclass
class Scene:
    """Everything but the ball. ``camera``: a lens (lens.CameraModel) the frames are seen
    through; ``codec``: four characters for OpenCV's VideoWriter (MJPG is lossy and always
    available); ``quality``: its JPEG quality; ``read_noise``/``shot_noise``: the sensor's
    Gaussian noise in levels and its growth with brightness (sigma = read + shot sqrt(I)).
    ``front``: arms, sticks or rackets drawn in front of the ball (they hide it); ``behind``:
    people or things moving behind the flight (the ball stays visible over them);
    ``jpeg_quality``: each frame JPEG-compressed at this quality before it is encoded (the
    blocks and ringing of a low-bitrate phone video; OpenCV's writers ignore a quality setting
    for most codecs); ``shake``: a
    hand-held camera, the whole image moved by up to this many px (uniform, zero mean, a new
    shift each frame; the truth stays in the steady frame's pixels). ``readout``: a rolling
    shutter, s from the top row's exposure to the bottom row's (the frame's time is the middle
    row's; negative: read from the bottom up); the ball is rendered row by row at its row's
    time. ``mains``: lamps on alternating current, their light rippling by this fraction at
    ``mains_hz`` (twice the mains frequency); each row integrates the ripple over the exposure,
    so with a rolling shutter dark and bright bands run through the frames. ``repeat``: frames
    that repeat the one before instead of their own (a phone's encoder filling a frame the
    sensor did not deliver). ``roll`` (degrees) and ``zoom`` (a fraction): a hand-held camera
    that also turns about its axis and moves along it, each frame rotated by up to ``roll``
    and scaled by up to 1 +- ``zoom`` about the image centre (uniform, zero mean), on top of
    ``shake``. ``gains``: the camera's auto exposure and white balance, gains(t) -> the (B, G, R)
    gains of the frame at time t, applied to the whole image before the sensor noise."""

    background: np.ndarray
    stick: Stick | None = None
    arms: list[Arm] = field(default_factory=list)
    read_noise: float = 2.0
    shot_noise: float = 0.15
    light_flicker: float = 0.01
    camera: Any = None
    codec: str = "MJPG"
    quality: float = 88.0
    front: list[Arm] = field(default_factory=list)
    behind: list[Arm] = field(default_factory=list)
    shake: float = 0.0
    jpeg_quality: float | None = None
    readout: float = 0.0
    mains: float = 0.0
    mains_hz: float = 100.0
    repeat: Sequence[int] = ()
    roll: float = 0.0
    zoom: float = 0.0
    gains: Callable[[float], Sequence[float]] | None = None

    @property
    def size(self) -> tuple[int, int]:
        return self.background.shape[1], self.background.shape[0]


def _distortion_maps(camera: Any, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """For each pixel of the image seen through the lens, where it is in the ideal image."""
    yy, xx = np.mgrid[0:height, 0:width]
    ideal = camera.undistort(np.column_stack([xx.ravel(), yy.ravel()]).astype(float))
    return ideal[:, 0].reshape(height, width).astype(np.float32), ideal[:, 1].reshape(height, width).astype(np.float32)


def _row_times(scene: Scene, t: float, height: int) -> np.ndarray:
    """Mid-exposure time of each row (s): the middle row's is the frame's time."""
    rows = np.arange(height, dtype=float)
    return t + scene.readout * (rows / max(height - 1, 1) - 0.5)


def _light(scene: Scene, row_t: np.ndarray, exposure: float, phase: float) -> np.ndarray:
    """Each row's light over its exposure: 1 + m sinc(f E) sin(2 pi f t + phase), the ripple
    averaged over the exposure (an exposure of whole ripple periods sees none)."""
    if scene.mains == 0.0:
        return np.ones_like(row_t)
    f = scene.mains_hz
    return 1.0 + scene.mains * float(np.sinc(f * exposure)) * np.sin(2.0 * math.pi * f * row_t + phase)


def centre_times(scene: Scene, times: np.ndarray, centre: Callable[[np.ndarray], np.ndarray], height: int) -> np.ndarray:
    """When the row holding the ball's centre was exposed, for each frame time (the rolling
    shutter's readout spreads a frame's rows over time)."""
    tt = np.asarray(times, dtype=float)
    tc = tt.copy()
    if scene.readout == 0.0:
        return tc
    for _ in range(6):  # a fixed point: the row depends on the time and the time on the row
        v = centre(tc)[:, 1]
        tc = tt + scene.readout * (np.clip(v, 0.0, height - 1) / max(height - 1, 1) - 0.5)
    return tc


def _draw_ball(scene: Scene, ball: np.ndarray, t: float, centre: Callable[[np.ndarray], np.ndarray], radius: float,
               exposure: float, rotation: Callable[[float], np.ndarray], texture: Callable[[np.ndarray], np.ndarray]) -> float:
    """Render the ball over the exposure into ``ball`` (float64 BGR, in place); each row at its
    own time under a rolling shutter. Returns the streak length (px) at the frame's time."""
    ends = centre(np.array([t - 0.5 * exposure, t + 0.5 * exposure]))
    streak = float(np.hypot(*(ends[1] - ends[0])))
    n = max(5, int(math.ceil(2.0 * streak)) + 1)
    offsets = (np.arange(n) + 0.5) / n * exposure - 0.5 * exposure
    height = ball.shape[0]
    if scene.readout == 0.0:
        ts = t + offsets
        rots = np.stack([rotation(float(s)) for s in ts])
        render_ball(ball, centre(ts), np.full(n, float(radius)), rots, texture, 3)
        return streak
    row_t = _row_times(scene, t, height)
    half = 0.5 * (abs(scene.readout) + exposure)
    span = centre(np.linspace(t - half, t + half, 9))[:, 1]
    lo = max(int(math.floor(span.min() - radius - 2)), 0)
    hi = min(int(math.ceil(span.max() + radius + 3)), height)
    for y in range(lo, hi):
        ts = row_t[y] + offsets
        c = centre(ts)
        if np.all(np.abs(c[:, 1] - y) > radius + 1.5):
            continue
        rots = np.stack([rotation(float(s)) for s in ts])
        # This row alone, with the ball where it was while the row was exposed.
        render_ball(ball[y : y + 1], c - np.array([0.0, y]), np.full(n, float(radius)), rots, texture, 3)
    return streak


def render_scene(
    path: str,
    scene: Scene,
    times: np.ndarray,
    centre: Callable[[np.ndarray], np.ndarray],
    radius: float,
    fps: float,
    exposure: float,
    texture: Callable[[np.ndarray], np.ndarray] | None = None,
    rotation: Callable[[float], np.ndarray] | None = None,
    held: Callable[[float], bool] | None = None,
    hidden: Sequence[int] = (),
    seed: int = 0,
) -> dict[str, np.ndarray]:
    """Write one frame per entry of ``times`` (s, mid-exposure) to ``path``; returns the truth.

    centre(t) -> (n, 2) ideal pixels of the ball; frames in ``hidden`` have no ball. ``held(t)``
    says when the ball is in a hand (then it moves with it and is not counted as visible).
    Returns t, pixel (ideal centre at mid-exposure of the row holding it), t_centre (that
    time: the frame's time without a rolling shutter), visible (bool), repeated (bool: the frame
    repeats the one before), radius, the frame's streak length (px over the exposure) and the
    camera shake's shift of each frame (px) and its whole motion (``motion``: 2 x 3 affine maps
    from the steady frame's pixels to the frame's)."""
    cv2 = require_cv2()
    rng = np.random.default_rng(seed)
    texture = texture or BallTexture()
    rotation = rotation or spinning(0.0)
    width, height = scene.size
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*scene.codec), fps, (width, height))
    if not writer.isOpened():
        raise OSError(f"OpenCV cannot write {path!r} with codec {scene.codec!r}")
    if scene.codec == "MJPG":
        writer.set(cv2.VIDEOWRITER_PROP_QUALITY, float(scene.quality))
    maps = _distortion_maps(scene.camera, width, height) if scene.camera is not None else None
    hidden_set = {int(i) for i in hidden}
    repeat_set = {int(i) for i in scene.repeat}
    visible = np.zeros(len(times), dtype=bool)
    repeated = np.zeros(len(times), dtype=bool)
    streak = np.zeros(len(times))
    shifts = np.zeros((len(times), 2))
    motions = np.repeat(np.array([[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]), len(times), axis=0)
    t_centre = centre_times(scene, np.asarray(times, dtype=float), centre, height)
    # (drawn only for a rippling light, so that other clips keep their noise)
    phase = float(rng.uniform(0.0, 2.0 * math.pi)) if scene.mains != 0.0 else 0.0
    last = None
    try:
        for i, t in enumerate(times):
            if i in repeat_set and last is not None:
                repeated[i] = True
                writer.write(last)
                continue
            light = _light(scene, _row_times(scene, float(t), height), exposure, phase)
            img = scene.background * (1.0 + scene.light_flicker * rng.uniform(-1.0, 1.0))
            if scene.stick is not None:
                scene.stick.draw(cv2, img, 1.0 + scene.stick.flicker * rng.uniform(-1.0, 1.0))
            for arm in scene.behind + scene.arms:
                arm.draw(cv2, img, float(t))
            c_mid = centre(np.array([t_centre[i]]))[0]
            if i not in hidden_set:
                ball = img.astype(np.float64)
                streak[i] = _draw_ball(scene, ball, float(t), centre, radius, exposure, rotation, texture)
                img = ball.astype(np.float32)
                inside = radius + 2 <= c_mid[0] <= width - 3 - radius and radius + 2 <= c_mid[1] <= height - 3 - radius
                free = not (held is not None and held(float(t)))
                clear = all(arm.distance(float(t), c_mid) > radius + 2 for arm in scene.arms)
                clear = clear and all(arm.distance(float(t), c_mid) > -radius for arm in scene.front)
                visible[i] = inside and free and clear
            for arm in scene.front:
                arm.draw(cv2, img, float(t))
            if scene.mains != 0.0:
                img = img * light.astype(np.float32)[:, None, None]
            if scene.gains is not None:
                img = img * np.asarray(scene.gains(float(t)), dtype=np.float32)[None, None, :]
            if scene.shake > 0:
                shift = rng.uniform(-scene.shake, scene.shake, 2)
                move = np.array([[1.0, 0.0, shift[0]], [0.0, 1.0, shift[1]]])
                if scene.roll > 0 or scene.zoom > 0:
                    # (drawn only for a turning camera, so that other clips keep their noise)
                    turn = math.radians(rng.uniform(-scene.roll, scene.roll))
                    k = 1.0 + rng.uniform(-scene.zoom, scene.zoom)
                    c = np.array([0.5 * (width - 1), 0.5 * (height - 1)])
                    rot = k * np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
                    move = np.column_stack([rot, c - rot @ c + shift])
                img = cv2.warpAffine(img, move, (width, height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
                shifts[i] = shift
                motions[i] = move
            sigma = scene.read_noise + scene.shot_noise * np.sqrt(np.clip(img, 0.0, 255.0))
            img = img + rng.normal(0.0, 1.0, img.shape).astype(np.float32) * sigma
            out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
            if maps is not None:
                out = cv2.remap(out, maps[0], maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            if scene.jpeg_quality is not None:
                ok, data = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(scene.jpeg_quality)])
                out = cv2.imdecode(data, cv2.IMREAD_COLOR)
            writer.write(out)
            last = out
    finally:
        writer.release()
    tt = np.asarray(times, dtype=float)
    return {"t": tt, "t_centre": t_centre, "pixel": centre(t_centre), "visible": visible, "repeated": repeated,
            "radius": np.full(len(tt), float(radius)), "streak": streak, "shift": shifts,
            "motion": motions}


def toss_video(
    path: str,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    speed: float = 3.4,
    angle: float = 72.0,
    diameter: float = 0.040,
    mass: float = 0.040,
    exposure: float = 1 / 120,
    seed: int = 3,
    codec: str = "MJPG",
    jpeg_quality: float | None = None,
    shake: float = 0.0,
    walker: bool = False,
    crossing: bool = False,
    duration: float = 1.45,
    readout: float = 0.0,
    mains: float = 0.0,
    repeat: Sequence[int] = (),
    roll: float = 0.0,
    zoom: float = 0.0,
    frame_times: Sequence[float] | None = None,
) -> dict[str, Any]:
    """A ball tossed by hand in front of a flickering metre stick, filmed side-on by a phone.

    Field conditions on request: ``jpeg_quality`` (frames JPEG-compressed first; 20-30 is a
    phone's low-bitrate look; ``codec`` "mp4v" with a .mp4 path for MPEG-4), ``shake`` (px, a hand-held camera), ``walker`` (a person walking across the room
    behind the flight), ``crossing`` (a stick swung through the view in front of the ball, after
    the apex), ``readout`` (s, a rolling shutter), ``mains`` (the lamps' light ripple at 100 Hz)
    ``repeat`` (frames that repeat the one before), ``roll`` and ``zoom`` (a camera that turns
    and moves along its axis as well as ``shake``: see :class:`Scene`), ``frame_times`` (s, increasing:
    the frames' own times instead of ``n / fps``, for a variable frame rate or frames the phone
    dropped; the file is still written at ``fps``, re-time it with a muxer). A fast, steep toss (``speed`` 5.2, ``angle`` 80) leaves the top of the frame and
    falls back into it.

    The metre stick stands at the left, its ends at (90, 425) and (90, 55) px (1 m = 370 px): the
    calibration ``--scale 90,425,90,55,1.0``. A hand enters from below, throws a small white
    ball (``diameter`` m, ``mass`` kg; flight from :func:`spinflight.simulate` with the paper
    preset's air) up and to the right, and drops away; the ball flies until it leaves the frame.
    Returns the truth (see :func:`render_scene`), the flight, the calibration, ``scale``, and
    ``release`` (the frame time of release, s).
    """
    from ..simulation import simulate
    from .calibration import scale_calibration

    scale = (90.0, 425.0, 90.0, 55.0, 1.0)
    cal = scale_calibration(list(scale))
    launch_px = np.array([250.0, 392.0])
    launch = cal.pixel_to_world(launch_px[None, :])[0]
    # The floor is far below the view: the flight is simulated from 1 m higher and moved down.
    lift = 1.0
    flight = simulate("paper", output_step=1e-3, speed=speed, angle=angle, spin=0.0, height=float(launch[1]) + lift,
                      diameter=diameter, mass=mass, max_time=max(1.5, duration + 0.1))
    release = 0.5 - 0.37 / fps  # between two frames
    times = np.arange(int(round(duration * fps))) / fps
    if frame_times is not None:
        times = np.asarray(frame_times, dtype=float)
        if times.ndim != 1 or len(times) < 2 or not np.all(np.diff(times) > 0):
            raise ValueError("frame_times must be an increasing sequence of at least 2 times (s)")
    vx, vz = speed * math.cos(math.radians(angle)), speed * math.sin(math.radians(angle))
    ppm = 370.0
    # The hand: rises with the ball to the release, slows and drops out of view.
    hand_off = np.array([0.0, 14.0])  # the ball sits on the fingers, above the palm

    def hand_key(dt: float, slow: float = 1.0) -> tuple[float, float, float]:
        p = launch_px + hand_off + slow * dt * ppm * np.array([vx, -vz])
        return (release + dt, float(p[0]), float(p[1]))

    arm = Arm(keys=(
        (0.0, 330.0, 560.0), (release - 0.28, 265.0, 470.0), hand_key(-0.10), hand_key(0.0),
        hand_key(0.06, 0.6), (release + 0.30, 300.0, 470.0), (release + 0.55, 360.0, 600.0),
    ))
    x0 = float(launch[0])

    def centre(ts: np.ndarray) -> np.ndarray:
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        tf = ts - release
        world = np.column_stack([x0 + np.interp(tf, flight.t, flight.x), np.interp(tf, flight.t, flight.z) - lift])
        out = cal.world_to_pixel(world)
        # Before the release the ball moves with the hand.
        keys = np.asarray(arm.keys)
        for k in np.flatnonzero(tf < 0):
            h = np.array([np.interp(ts[k], keys[:, 0], keys[:, 1]), np.interp(ts[k], keys[:, 0], keys[:, 2])])
            out[k] = h - hand_off
        return out

    behind = []
    if walker:  # a person crossing the room behind the flight: a large, slow, dark shape
        behind.append(Arm(keys=((0.0, -120.0, 330.0), (duration, width + 160.0, 300.0)), elbow=(0.0, 260.0),
                           width=110.0, hand=48.0))
    front = []
    if crossing:  # a stick swept across the view in front of the ball, over it 0.35 s after the release
        tc = release + 0.35
        bx, by = (float(c) for c in centre(np.array([tc]))[0])
        front.append(Arm(keys=((tc - 0.2, bx - 170.0, by + 100.0), (tc, bx + 30.0, by + 100.0), (tc + 0.2, bx + 230.0, by + 100.0)),
                         elbow=(-60.0, -200.0), width=9.0, hand=5.0))
    scene = Scene(background=textured_background(width, height, seed=seed),
                  stick=Stick(a=(90.0, 425.0), b=(90.0, 55.0), width=14.0), arms=[arm], codec=codec,
                  jpeg_quality=jpeg_quality, shake=shake, front=front, behind=behind, readout=readout, mains=mains,
                  repeat=tuple(repeat), roll=roll, zoom=zoom)
    radius = 0.5 * diameter * ppm
    truth: dict[str, Any] = render_scene(path, scene, times, centre, radius, fps, exposure, texture=WhiteTexture(),
                                         held=lambda t: t < release, seed=seed)
    truth.update(flight=flight, calibration=cal, scale=scale, release=release, launch_x=x0, lift=lift)
    return truth


#: Calibration of :func:`cluttered_flight_video`: (10, 230) and (310, 230) px are 3 m apart.
CLUTTER_SCALE = (10.0, 230.0, 310.0, 230.0, 3.0)


def cluttered_flight_video(
    path: str,
    colour: str = "yellow",
    radius: float = 6.0,
    exposure: float = 1 / 2000,
    fps: float = 120.0,
    frames: int = 48,
    speed: float = 8.0,
    angle: float = 25.0,
    spin: float = 1500.0,
    height: float = 0.8,
    width: int = 320,
    image_height: int = 240,
    camera: Any = None,
    codec: str = "MJPG",
    seed: int = 0,
    readout: float = 0.0,
    mains: float = 0.0,
    repeat: Sequence[int] = (),
    bat: bool = False,
) -> dict[str, Any]:
    """A throw across a cluttered wall, filmed side-on: textured uneven background, a
    flickering striped stick, an arm that swings in behind the ball and leaves, sensor noise,
    MJPEG compression, motion blur over ``exposure`` and optionally a lens (``camera``).

    The flight is :func:`spinflight.simulate` (paper preset, topspin ``spin`` rpm); 100 px = 1 m
    (:data:`CLUTTER_SCALE`, in ideal pixels), ball ``radius`` px drawn ``colour`` (white or
    yellow). Returns the truth of :func:`render_scene` plus the flight and calibration."""
    from ..simulation import simulate
    from .calibration import scale_calibration

    cal = scale_calibration(list(CLUTTER_SCALE))
    flight = simulate("paper", output_step=1e-4, speed=speed, angle=angle, spin=spin, height=height, max_time=2.0)
    times = np.arange(frames) / fps

    def centre(ts: np.ndarray) -> np.ndarray:
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        return cal.world_to_pixel(np.column_stack([0.15 + np.interp(ts, flight.t, flight.x), np.interp(ts, flight.t, flight.z)]))

    span = times[-1]
    # The arm swings up from the bottom right behind the path the ball has already flown, then
    # drops away: a large moving blob close to the flight.
    arm = Arm(keys=((0.1 * span, 240.0, 300.0), (0.45 * span, 150.0, 185.0), (0.7 * span, 110.0, 200.0),
                    (0.95 * span, 180.0, 320.0)), elbow=(120.0, 110.0), width=22.0, hand=12.0)
    bg = textured_background(width, image_height, seed=seed + 7, base=(120.0, 135.0, 150.0))
    arms: list[Any] = [arm]
    if bat:
        # The bat has just hit the ball at t = 0 and follows through, its barrel moving at about
        # half the ball's speed at first, turning away after: close to the ball for a few frames.
        u0, v0 = (float(c) for c in centre(np.array([0.0]))[0])
        length = 9.0 * radius
        pivot = (u0 - radius - 0.9 * radius, v0 + 0.8 * length)
        omega = 0.5 * speed * 100.0 / length  # rad/s (100 px = 1 m)
        arms.append(Bat(pivot=pivot, keys=((-0.05, -0.05 * omega), (0.0, 0.0), (0.12, 0.12 * omega), (0.3, 1.9)),
                        length=length, width=1.8 * radius, exposure=exposure))
    scene = Scene(background=bg, stick=Stick(a=(0.72 * width, 0.93 * image_height), b=(0.72 * width, 0.12 * image_height),
                                             width=6.0, bands=10), arms=arms, camera=camera, codec=codec,
                  readout=readout, mains=mains, repeat=tuple(repeat))
    texture = WhiteTexture() if colour == "white" else BallTexture()
    if colour not in ("white", "yellow"):
        raise ValueError(f"colour = {colour!r} is not allowed: white or yellow")
    truth: dict[str, Any] = render_scene(path, scene, times, centre, radius, fps, exposure, texture=texture,
                                         rotation=spinning(spin), seed=seed)
    truth.update(flight=flight, calibration=cal, scale=CLUTTER_SCALE, x_offset=0.15)
    return truth



@dataclass(frozen=True)
class Person:
    """Someone walking across the view behind the flight: legs, a torso in a ``shirt`` colour
    (BGR) and a head, ``height`` px tall, the feet at ``feet`` (u, v px) at time 0, walking at
    ``speed`` px/s to the right (negative: to the left)."""

    feet: tuple[float, float]
    speed: float
    height: float = 110.0
    shirt: tuple[float, float, float] = (40.0, 200.0, 222.0)  # a tennis-yellow shirt

    def draw(self, cv2: Any, img: np.ndarray, t: float) -> None:
        u = self.feet[0] + self.speed * t
        v = self.feet[1]
        h = self.height
        sh = 16
        p = lambda a, b: (int(round(a * sh)), int(round(b * sh)))  # noqa: E731
        stride = 0.12 * h * math.sin(2.0 * math.pi * 1.8 * t)
        for side in (-1.0, 1.0):
            cv2.line(img, p(u, v - 0.47 * h), p(u + side * stride, v), (60.0, 50.0, 45.0), int(0.09 * h), cv2.LINE_AA, 4)
        cv2.ellipse(img, p(u, v - 0.66 * h), (int(0.13 * h * sh), int(0.2 * h * sh)), 0.0, 0.0, 360.0, self.shirt, -1,
                    cv2.LINE_AA, 4)
        cv2.circle(img, p(u, v - 0.93 * h), int(0.07 * h * sh), tuple(float(c) for c in SKIN), -1, cv2.LINE_AA, 4)

    def distance(self, t: float, point: np.ndarray) -> float:
        u = self.feet[0] + self.speed * t
        return float(np.hypot(point[0] - u, point[1] - (self.feet[1] - 0.66 * self.height))) - 0.13 * self.height


@dataclass(frozen=True)
class Shadow:
    """The ball's shadow on the court: where the sunlight the ball blocks would have fallen,
    ``place(t)`` -> (u, v) px, a soft ellipse with semi-axes ``axes`` px where the court's light
    falls to ``shade`` of its own (the sky still lights it)."""

    place: Callable[[float], np.ndarray]
    axes: tuple[float, float]
    shade: float = 0.5
    exposure: float = 0.0

    def draw(self, cv2: Any, img: np.ndarray, t: float) -> None:
        h, w = img.shape[:2]
        times = [t] if self.exposure <= 0 else list(t + (np.arange(7) + 0.5) / 7 * self.exposure - 0.5 * self.exposure)
        pts = np.array([self.place(float(s)) for s in times])
        a, b = self.axes
        u0, u1 = int(max(pts[:, 0].min() - a - 3, 0)), int(min(pts[:, 0].max() + a + 4, w))
        v0, v1 = int(max(pts[:, 1].min() - b - 3, 0)), int(min(pts[:, 1].max() + b + 4, h))
        if u1 <= u0 or v1 <= v0:
            return
        yy, xx = np.mgrid[v0:v1, u0:u1].astype(np.float32)
        cover = np.zeros(xx.shape, np.float32)
        for cu, cv in pts:
            d = np.sqrt(((xx - cu) / a) ** 2 + ((yy - cv) / b) ** 2)
            cover += np.clip((1.0 - d) * min(a, b) + 0.5, 0.0, 1.0)  # about a pixel of soft edge
        cover /= len(pts)
        img[v0:v1, u0:u1] *= (1.0 - (1.0 - self.shade) * cover)[:, :, None]

    def distance(self, t: float, point: np.ndarray) -> float:
        return math.inf  # on the court: it never hides the ball


@dataclass(frozen=True)
class OtherBall:
    """A second ball in the scene, ``path(t)`` -> (u, v) px, ``radius`` px (a ball bounced or
    rolled by someone else, farther away)."""

    path: Callable[[np.ndarray], np.ndarray]
    radius: float
    exposure: float = 0.0

    def draw(self, cv2: Any, img: np.ndarray, t: float) -> None:
        ts = t + ((np.arange(7) + 0.5) / 7 - 0.5) * self.exposure
        ball = img.astype(np.float64)
        render_ball(ball, self.path(ts), np.full(len(ts), self.radius), np.repeat(np.eye(3)[None], len(ts), axis=0),
                    BallTexture(), 3)
        img[:] = ball.astype(img.dtype)

    def distance(self, t: float, point: np.ndarray) -> float:
        return float(np.hypot(*(self.path(np.array([t]))[0] - point))) - self.radius


#: Calibration of :func:`court_video`: the flight's plane, 80 px per m, the origin (x = 0 at the
#: hitting point's foot, z = 0 on the court) at (60, 450) px.
COURT_SCALE = (60.0, 450.0, 860.0, 450.0, 10.0)


def court_video(
    path: str,
    fps: float = 60.0,
    frames: int = 30,
    width: int = 960,
    height: int = 540,
    speed: float = 24.0,
    angle: float = 8.0,
    spin: float = 2000.0,
    launch_height: float = 1.0,
    exposure: float = 1 / 250,
    seed: int = 11,
    codec: str = "FFV1",
    shadow: bool = False,
    other_ball: str | None = None,
    person: bool = False,
    gains: Callable[[float], Sequence[float]] | None = None,
    racket: bool = True,
) -> dict[str, Any]:
    """A groundstroke filmed side-on from the stands by a phone: a tennis ball (67 mm, optic
    yellow, ``spin`` rpm of topspin, :func:`spinflight.simulate` with the paper preset) hit at
    ``speed`` m/s and ``angle`` deg from ``launch_height`` m at t = 0 (mid-exposure of frame 0),
    80 px per m in its plane (:data:`COURT_SCALE`; the ball is 2.7 px in radius), a streak of
    ``exposure`` x the speed (8 px at 1/250 s), the racket swinging through after the hit.

    Field conditions on request: ``shadow`` (sunshine from behind the camera's left: the ball's
    shadow runs over the court in front of its plane), ``other_ball`` ("bouncing": a ball bounced
    on the spot by a player behind the flight's plane, 1.6 times as far from the camera;
    "rolling": one rolling along the court there; "both"), ``person`` (someone in a yellow shirt walking
    behind the flight, the ball crossing in front of the shirt), ``gains`` (the camera's auto
    exposure and white balance, see :class:`Scene`). Written losslessly (FFV1) by default, to be
    encoded as a phone would. Returns the truth (:func:`render_scene`), the flight, the
    calibration and ``scale``."""
    from ..simulation import simulate
    from .calibration import scale_calibration

    cal = scale_calibration(list(COURT_SCALE))
    ppm = 80.0
    flight = simulate("paper", output_step=1e-4, speed=speed, angle=angle, spin=spin, height=launch_height,
                      max_time=max(1.0, frames / fps + 0.1))
    times = np.arange(frames) / fps
    x0 = 0.5

    def world(ts: np.ndarray) -> np.ndarray:
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        return np.column_stack([x0 + np.interp(ts, flight.t, flight.x), np.interp(ts, flight.t, flight.z)])

    def centre(ts: np.ndarray) -> np.ndarray:
        return cal.world_to_pixel(world(ts))

    bg = court_scene_background(width, height, cal, seed=seed, net_x=6.4)
    # The court in front of the flight's plane, seen from above: below the plane's ground line.
    ground = int(round(cal.world_to_pixel(np.array([[0.0, 0.0]]))[0][1]))
    radius = 0.5 * 0.067 * ppm
    behind: list[Any] = []
    if shadow:
        # Sun 40 deg high, behind the camera's left: a point at height z casts its shadow
        # z cot(40 deg) away, half of it along the flight and the rest towards the camera,
        # where the court (seen from 0.4 of the plane's distance up) is foreshortened.
        reach = 1.0 / math.tan(math.radians(40.0))

        def place(t: float) -> np.ndarray:
            x, z = world(np.array([t]))[0]
            return np.array([60.0 + ppm * (x + 0.5 * reach * z), ground + 0.4 * ppm * 0.87 * reach * z])

        behind.append(Shadow(place, axes=(1.5 * radius, 0.6 * radius), exposure=exposure))
    if other_ball not in (None, "bouncing", "rolling", "both"):
        raise ValueError(f"other_ball = {other_ball!r} is not allowed: choose 'bouncing', 'rolling', 'both' or None")
    if other_ball in ("bouncing", "both"):
        far = ppm / 1.6  # px per m in its plane
        up = math.sqrt(2.0 * 9.81 * 0.9)  # hops 0.9 m high

        def bounce(ts: np.ndarray) -> np.ndarray:
            s = np.mod(np.atleast_1d(ts) + 0.31, 2.0 * up / 9.81)
            z = up * s - 0.5 * 9.81 * s * s
            return np.column_stack([np.full(len(s), 640.0), ground - 30.0 - far * z])

        behind.append(OtherBall(bounce, radius / 1.6, exposure))
    if other_ball in ("rolling", "both"):
        behind.append(OtherBall(lambda ts: np.column_stack([820.0 - 110.0 * np.atleast_1d(ts),
                                                            np.full(len(np.atleast_1d(ts)), ground - 32.0)]),
                                radius / 1.6, exposure))
    if person:
        # Crossing behind the flight where the ball passes about half-way through the clip.
        mid = centre(np.array([0.5 * times[-1]]))[0]
        behind.append(Person(feet=(float(mid[0]) - 40.0, float(ground) - 12.0), speed=80.0, height=150.0))
    arms: list[Any] = []
    if racket:
        u0, v0 = (float(c) for c in centre(np.array([0.0]))[0])
        length = 70.0
        omega = 0.5 * speed * ppm / length
        arms.append(Bat(pivot=(u0 - 8.0, v0 + 0.8 * length), keys=((-0.05, -0.05 * omega), (0.0, 0.0),
                                                                  (0.08, 0.08 * omega), (0.25, 2.2)),
                        length=length, width=6.0, exposure=exposure, colour=(40.0, 40.0, 45.0)))
    scene = Scene(background=bg, arms=arms, behind=behind, codec=codec, gains=gains, light_flicker=0.0)
    truth: dict[str, Any] = render_scene(path, scene, times, centre, radius, fps, exposure, texture=BallTexture(),
                                         rotation=spinning(spin), seed=seed)
    truth.update(flight=flight, calibration=cal, scale=COURT_SCALE, x_offset=x0)
    return truth


def chessboard_views(camera: Any, poses: Sequence[tuple[Sequence[float], Sequence[float]]], pattern: tuple[int, int] = (9, 6),
                     square: float = 0.025, supersample: int = 3, noise: float = 1.5, seed: int = 0) -> list[np.ndarray]:
    """Chessboard images (uint8 BGR) seen through ``camera``'s lens from ``poses`` = (rotation
    vector, translation) of the board (m, camera frame: x right, y down, z forward).

    Each supersampled pixel is undistorted, its ray cut with the board plane (through the
    board-to-image homography K [r1 r2 t]) and coloured by the square it hits; the board has one
    square of white margin around the ``pattern`` of inner corners."""
    cv2 = require_cv2()
    rng = np.random.default_rng(seed)
    w, h = camera.size
    ss = supersample
    yy, xx = np.mgrid[0 : h * ss, 0 : w * ss]
    px = np.column_stack([(xx.ravel() + 0.5) / ss - 0.5, (yy.ravel() + 0.5) / ss - 0.5])
    ideal = camera.undistort(px)
    views = []
    cols, rows = pattern
    for rvec, tvec in poses:
        r, _ = cv2.Rodrigues(np.asarray(rvec, dtype=float))
        hmat = camera.matrix @ np.column_stack([r[:, 0], r[:, 1], np.asarray(tvec, dtype=float)])
        q = np.column_stack([ideal, np.ones(len(ideal))]) @ np.linalg.inv(hmat).T
        bx, by = q[:, 0] / q[:, 2] / square, q[:, 1] / q[:, 2] / square
        on_board = (bx > -2) & (bx < cols + 1) & (by > -2) & (by < rows + 1) & (q[:, 2] * np.sign(np.linalg.det(hmat)) > 0)
        black = ((np.floor(bx) + np.floor(by)) % 2 == 0) & (bx > -1) & (bx < cols) & (by > -1) & (by < rows)
        value = np.where(on_board, np.where(black, 25.0, 230.0), 110.0)
        img = value.reshape(h, ss, w, ss).mean(axis=(1, 3))
        img = img + rng.normal(0.0, noise, img.shape)
        views.append(np.repeat(np.clip(np.rint(img), 0, 255).astype(np.uint8)[:, :, None], 3, axis=2))
    return views


def board_poses(count: int = 9, distance: float = 0.38, seed: int = 0) -> list[tuple[list[float], list[float]]]:
    """Varied board poses that keep a 9x6 board of 25 mm squares inside a 640x480 view."""
    rng = np.random.default_rng(seed)
    out = []
    # Board centres on a 3 x 3 grid over the view (the corners constrain k2), tilts at random.
    grid = [(gx, gy) for gy in (-1, 0, 1) for gx in (-1, 0, 1)]
    for k in range(count):
        tilt = rng.uniform(-0.45, 0.45, 2)
        spin = rng.uniform(-0.3, 0.3)
        gx, gy = grid[k % len(grid)]
        offset = np.array([0.06 * gx, 0.04 * gy]) * distance / 0.4 + rng.uniform(-0.005, 0.005, 2)
        # Centre the 0.2 x 0.125 m board (inner corners) on the optical axis, then shift.
        r, _ = require_cv2().Rodrigues(np.array([tilt[0], tilt[1], spin]))
        centre_board = np.array([0.1, 0.0625, 0.0])
        t = np.array([offset[0], offset[1], distance * rng.uniform(0.85, 1.15)]) - r @ centre_board
        out.append(([tilt[0], tilt[1], spin], t.tolist()))
    return out


__all__ = ["Arm", "Bat", "OtherBall", "Person", "Scene", "Shadow", "Stick", "WhiteTexture", "board_poses",
           "chessboard_views", "court_scene_background", "court_video", "cluttered_flight_video", "render_scene", "rotation_about", "textured_background", "toss_video"]
