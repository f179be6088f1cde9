"""The live session's controls: controller samples in, the events the engine gets (and the
recording holds) out.

`LiveControls.route(sample)` runs on the input thread for every controller sample (times
already rebased) and returns the events to record and feed, in order:
- buttons become actions here, through the bindings' button table (`vr.bindings`): a rising
  edge of a bound button is an `ActionEvent` (so replay, which feeds the recording to a
  default `Session`, does exactly what the live session did whatever the bindings were), and
  the sample fed and recorded carries no buttons;
- the "menu" button of the off hand opens and closes the in-headset menu (`vr.menu`). While
  it is open, the drawing hand's aim ray highlights the row it points at, and a trigger press
  picks it: the pick is an `ActionEvent` and the press is masked out of the samples (trigger
  0), fed and recorded alike, so it draws nothing. A press belongs to what it started on: one
  that began before the menu opened keeps drawing until released, one that began on the menu
  stays masked until released even if the menu closed meanwhile;
- in scrub mode (the menu's "scrub" row) the drawing hand's thumbstick x moves the chain's
  parameter (rate control, `SCRUB_SPEED` per second at full tilt) and emits `scrub_chain`
  actions at most `SCRUB_RATE` times a second; its thumbstick is masked (0, 0) meanwhile,
  so the engine's stick-right redo does not fire. The menu button ends scrub mode.
The engine thread keeps the menu's view of the session current with `update_context`.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
from dataclasses import dataclass

import numpy as np

from squidgets3d.engine import StrokeBuilder
from squidgets3d.events import ACTIONS, WORKFLOWS, ActionEvent, ControllerSample, InputEvent, Pose
from vr.bindings import DEFAULT_BINDINGS, Bindings
from vr.menu import MenuContext, MenuItem, MenuPanel, menu_items, pointing_ray

logger = logging.getLogger(__name__)

_BUILDER = StrokeBuilder("right")
PRESS, RELEASE = _BUILDER.press, _BUILDER.release  # the engine's stroke thresholds
SCRUB_SPEED = 0.5  # chain parameter per second at full thumbstick tilt
SCRUB_RATE = 15.0  # scrub_chain actions per second at most
SCRUB_DEADZONE = 0.15  # thumbstick x below this moves nothing


@dataclass(frozen=True)
class MenuView:
    """What to draw of the menu now: open, its rows, the panel, the highlighted row, the
    drawing hand's ray (origin, end) while it points at the panel."""

    open: bool
    items: tuple[MenuItem, ...] = ()
    panel: MenuPanel | None = None
    highlighted: int | None = None
    ray: tuple[np.ndarray, np.ndarray] | None = None
    scrubbing: str | None = None
    scrub_parameter: float = 0.0


class LiveControls:
    """Buttons, menu and scrub mode between OpenXR samples and the engine (see the module)."""

    def __init__(self, bindings: Bindings = DEFAULT_BINDINGS) -> None:
        self.bindings = bindings
        self.drawing_hand = bindings.drawing_hand
        self.off_hand = bindings.off_hand
        self.menu_open = False
        self.highlighted: int | None = None
        self.scrubbing: str | None = None
        self.scrub_parameter = 0.0
        self.picked: list[MenuItem] = []  # every pick, in order (for the summary and tests)
        self._context = MenuContext()
        self._items: tuple[MenuContext, str | None, tuple[MenuItem, ...]] | None = None
        self._lock = threading.Lock()
        self._buttons: dict[str, frozenset[str]] = {}
        self._trigger: dict[str, float] = {}
        self._press_owner: str | None = None  # "draw" | "menu" | None: the drawing trigger
        self._grip: Pose | None = None  # the off hand's, where the panel hangs
        self._ray: tuple[np.ndarray, np.ndarray] | None = None
        self._scrub_time: float | None = None
        self._scrub_sent = (-np.inf, np.nan)  # (time, parameter) of the last scrub_chain

    # ------------------------------------------------------------- engine thread
    def update_context(self, context: MenuContext) -> None:
        """The menu's view of the session (the engine thread, after an edit)."""
        with self._lock:
            self._context = context

    @property
    def context(self) -> MenuContext:
        with self._lock:
            return self._context

    # ------------------------------------------------------------- input thread
    def items(self) -> tuple[MenuItem, ...]:
        """The rows now (made again only when the context or scrub mode changed)."""
        context, scrubbing = self.context, self.scrubbing
        cached = self._items
        if cached is None or cached[0] is not context or cached[1] != scrubbing:
            cached = (
                context,
                scrubbing,
                menu_items(context, self.drawing_hand, scrubbing=scrubbing),
            )
            self._items = cached
        return cached[2]

    def panel(self) -> MenuPanel | None:
        grip = self._grip
        return None if grip is None else MenuPanel.at_hand(grip, len(self.items()))

    def view(self) -> MenuView:
        """A snapshot for the frame loop."""
        items = self.items()
        grip = self._grip
        return MenuView(
            open=self.menu_open,
            items=items,
            panel=None if grip is None else MenuPanel.at_hand(grip, len(items)),
            highlighted=self.highlighted,
            ray=self._ray,
            scrubbing=self.scrubbing,
            scrub_parameter=self.scrub_parameter,
        )

    def route(self, sample: ControllerSample) -> list[InputEvent]:
        """The events for one controller sample: actions first, then the masked sample."""
        hand, t = sample.hand, sample.time
        out: list[InputEvent] = []
        pressed = sample.buttons - self._buttons.get(hand, frozenset())
        self._buttons[hand] = sample.buttons
        for button in sorted(pressed):
            out.extend(self._button(button, hand, t))
        trigger, stick = sample.trigger, sample.thumbstick
        if hand == self.off_hand:
            grip = sample.grip_pose if sample.grip_pose is not None else sample.pose
            if sample.tracking_valid:
                self._grip = grip
        elif hand == self.drawing_hand:
            out.extend(self._point_and_pick(sample))
            if self._press_owner == "menu":
                trigger = 0.0
            if self.scrubbing is not None:
                out.extend(self._scrub(sample))
                stick = (0.0, 0.0)
        if sample.buttons or trigger != sample.trigger or stick != sample.thumbstick:
            sample = dataclasses.replace(
                sample, buttons=frozenset(), trigger=trigger, thumbstick=stick
            )
        out.append(sample)
        return out

    def _button(self, button: str, hand: str, t: float) -> list[InputEvent]:
        action = self.bindings.buttons.get(button)
        if action is None:
            return []
        if action == "menu":
            if hand != self.off_hand:
                return []
            self.menu_open = not self.menu_open
            self.highlighted = None
            if self.menu_open:
                self.scrubbing = None  # the menu button ends scrub mode
            logger.info("menu %s", "opened" if self.menu_open else "closed")
            return []
        if action == "cycle_workflow":
            with self._lock:
                current = self._context.workflow
                following = WORKFLOWS[(WORKFLOWS.index(current) + 1) % len(WORKFLOWS)]
                # optimistic: a second press before the engine answers cycles on
                self._context = dataclasses.replace(self._context, workflow=following)
            return [ActionEvent(t, "set_workflow", following)]
        if action not in ACTIONS:
            logger.warning("button %s: this engine has no action %r; ignored", button, action)
            return []
        return [ActionEvent(t, action)]

    def _point_and_pick(self, sample: ControllerSample) -> list[InputEvent]:
        previous = self._trigger.get(sample.hand, 0.0)
        self._trigger[sample.hand] = sample.trigger
        rising = sample.trigger >= PRESS > previous
        if self.menu_open and sample.tracking_valid:
            self._highlight(sample.pose)
        else:
            self.highlighted, self._ray = None, None
        out: list[InputEvent] = []
        if rising:
            self._press_owner = "menu" if self.menu_open else "draw"
            if self.menu_open:
                out.extend(self._pick(sample.time))
        elif sample.trigger <= RELEASE:
            self._press_owner = None
        return out

    def _highlight(self, aim: Pose) -> None:
        panel = self.panel()
        origin, direction = pointing_ray(aim)
        hit = panel.hit(origin, direction) if panel is not None else None
        if hit is None:
            self.highlighted, self._ray = None, None
        else:
            self.highlighted, self._ray = hit[0], (origin, hit[1])

    def _pick(self, t: float) -> list[InputEvent]:
        items = self.items()
        if self.highlighted is None or not 0 <= self.highlighted < len(items):
            return []
        item = items[self.highlighted]
        if not item.pickable:
            return []
        self.picked.append(item)
        logger.info("menu pick: %s", item.label)
        if item.key == "scrub":
            self._toggle_scrub(item.argument)
            return []
        if item.action is None or item.action not in ACTIONS:
            return []
        if item.key.startswith("constraint:"):  # optimistic, until the engine's context
            with self._lock:
                self._context = dataclasses.replace(
                    self._context,
                    constraints=tuple(
                        (n, not on if n == item.argument else on)
                        for n, on in self._context.constraints
                    ),
                )
        if item.action == "set_workflow":
            with self._lock:
                self._context = dataclasses.replace(self._context, workflow=str(item.argument))
        return [ActionEvent(t, item.action, item.argument)]

    def _toggle_scrub(self, chain: str | None) -> None:
        if self.scrubbing is not None or chain is None:
            self.scrubbing = None
            return
        context = self.context
        self.scrubbing = chain
        index = context.chains.index(chain) if chain in context.chains else -1
        self.scrub_parameter = context.chain_parameters[index] if index >= 0 else 0.0
        self._scrub_time = None
        self._scrub_sent = (-np.inf, np.nan)
        self.menu_open, self.highlighted = False, None  # the trigger draws again

    def _scrub(self, sample: ControllerSample) -> list[InputEvent]:
        t, x = sample.time, sample.thumbstick[0]
        last, self._scrub_time = self._scrub_time, t
        if last is None or abs(x) < SCRUB_DEADZONE:
            return []
        moved = self.scrub_parameter + x * SCRUB_SPEED * (t - last)
        self.scrub_parameter = float(np.clip(moved, 0.0, 1.0))
        sent_time, sent_value = self._scrub_sent
        if t - sent_time < 1.0 / SCRUB_RATE or self.scrub_parameter == sent_value:
            return []
        self._scrub_sent = (t, self.scrub_parameter)
        return [ActionEvent(t, "scrub_chain", f"{self.scrubbing}={self.scrub_parameter:.4f}")]
