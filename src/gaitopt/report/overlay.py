"""The film's text: the running line and distance bar, the corner's view, the closing
banner of the outcome, and the filmstrip's contact labels (Pillow's bundled font)."""

from __future__ import annotations

from typing import Any

import numpy as np


def outcome_lines(outcome: Any, *, d_exp_m: float, cut: bool) -> list[str]:
    """The film's closing text: what ended the trial, and its fitness.

    Args:
        outcome: the trial's ``TrialOutcome``.
        d_exp_m: the trial's experimental distance.
        cut: the film's length, not the trial, ended it (no fitness then).
    """
    d, t = outcome.distance_m, outcome.time_s
    fitness = f"fitness f = {outcome.fitness:.3f}"
    if cut:
        return [f"FILM CUT at {t:.1f} s: {d:.2f} m so far", "the trial goes on; no fitness"]
    if outcome.reason == "reached":
        return [f"REACHED d_exp = {d_exp_m:g} m in {t:.1f} s", fitness]
    if outcome.reason == "fell":
        return [f"FELL after {t:.1f} s, {d:.2f} m from the start", fitness]
    if outcome.reason == "timeout":
        return [f"TIME LIMIT {t:.0f} s: {d:.2f} m of {d_exp_m:g} m", fitness]
    if outcome.reason == "unstable":
        return [f"SIMULATION UNSTABLE at {t:.1f} s", fitness]
    return [outcome.reason.upper(), fitness]


def contact_state(force_left_n: float, force_right_n: float, threshold_n: float) -> str:
    """Which feet the heel FSRs say are down."""
    left, right = force_left_n > threshold_n, force_right_n > threshold_n
    if left and right:
        return "both feet down"
    if left:
        return "left foot down"
    if right:
        return "right foot down"
    return "both feet up"


class Overlay:
    """Writes text and the distance bar into a frame (Pillow's bundled font)."""

    def __init__(self, height_px: int) -> None:
        from PIL import ImageFont

        self.size = max(9, height_px // 19)
        self.font = ImageFont.load_default(size=self.size)
        self.small = ImageFont.load_default(size=max(8, int(self.size * 0.8)))
        self.big = ImageFont.load_default(size=max(10, int(self.size * 1.6)))

    def _text(self, draw: Any, xy: tuple[int, int], text: str, font: Any, **kw: Any) -> None:
        draw.text(
            xy,
            text,
            font=font,
            fill=(255, 255, 255),
            stroke_width=1 if font.size < 16 else 2,
            stroke_fill=(0, 0, 0),
            **kw,
        )

    def draw(
        self,
        frame: np.ndarray,
        lines: list[str],
        *,
        corner: str = "",
        progress: tuple[float, float, float] | None = None,
        banner: list[str] | None = None,
    ) -> np.ndarray:
        """``lines`` top left, ``corner`` bottom right, a bar of ``progress`` = (d, d_exp,
        mark spacing) along the bottom, ``banner`` large in the middle."""
        from PIL import Image, ImageDraw

        image = Image.fromarray(frame)
        draw = ImageDraw.Draw(image)
        width, height = image.size
        pad = self.size // 2
        y = pad
        for line in lines:
            if line:
                self._text(draw, (pad, y), line, self.font)
            y += int(self.size * 1.3)
        bar_top = height - pad - self.size
        if progress is not None:
            d, d_exp, every = progress
            left, right = pad, int(width * 0.6)
            fill = left + int((right - left) * min(1.0, max(0.0, d / d_exp)))
            bottom = bar_top + self.size // 2
            draw.rectangle(
                (left, bar_top, right, bottom), fill=(40, 40, 40), outline=(255, 255, 255)
            )
            if fill > left:
                draw.rectangle((left, bar_top, fill, bottom), fill=(230, 60, 40))
            if every > 0:
                for k in range(1, int(d_exp / every + 1e-9) + 1):
                    x = left + int((right - left) * k * every / d_exp)
                    draw.line((x, bar_top, x, bottom), fill=(255, 255, 255))
            self._text(
                draw, (right + pad, bar_top - 2), f"{d:.2f} m of d_exp = {d_exp:g} m", self.small
            )
        if corner:
            w = draw.textlength(corner, font=self.small)
            y_corner = bar_top - int(self.small.size * 1.5)
            self._text(draw, (int(width - pad - w), y_corner), corner, self.small)
        if banner:
            heights = [int(self.big.size * 1.35)] * len(banner)
            widths = [draw.textlength(b, font=self.big) for b in banner]
            box_w, box_h = max(widths) + 2 * pad, sum(heights) + pad
            x0, y0 = (width - box_w) / 2, height * 0.2  # above the robot
            shade = Image.new("RGBA", image.size, (0, 0, 0, 0))
            ImageDraw.Draw(shade).rectangle((x0, y0, x0 + box_w, y0 + box_h), fill=(0, 0, 0, 170))
            image = Image.alpha_composite(image.convert("RGBA"), shade).convert("RGB")
            draw = ImageDraw.Draw(image)
            yy = y0 + pad // 2
            for text, w, h in zip(banner, widths, heights, strict=True):
                self._text(draw, (int((width - w) / 2), int(yy)), text, self.big)
                yy += h
        return np.asarray(image)
