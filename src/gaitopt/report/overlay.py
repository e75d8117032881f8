"""The film's text: the running line and distance bar, the corner's view, the closing
banner of the outcome, and the filmstrip's contact labels (Pillow's bundled font)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def outcome_lines(outcome: Any, *, d_exp_m: float, cut: bool) -> list[str]:
    """The end card's text: what ended the trial, its average speed and its fitness in
    words (higher is better; 1 or more only where the robot reached the finish).

    Args:
        outcome: the trial's ``TrialOutcome``.
        d_exp_m: the trial's experimental distance.
        cut: the film's length, not the trial, ended it (no fitness then).
    """
    d, t = outcome.distance_m, outcome.time_s
    speed = _keep(f"average speed {outcome.speed_mps * 100:.1f} cm/s")
    if cut:
        return [
            f"{_keep(f'FILM CUT at {t:.1f} s:')} {_keep(f'{d:.2f} m so far')}",
            speed,
            f"{_keep('the trial goes on;')} {_keep('no fitness')}",
        ]
    fitness = _keep(f"fitness {outcome.fitness:.3f}")
    if outcome.reason == "reached":
        head = f"{_keep('REACHED the finish')} {_keep(f'({d_exp_m:g} m) in {t:.1f} s')}"
        meaning = ["(higher is better;", "1 or more:", "it reached the finish)"]
    else:
        head = {
            "fell": f"{_keep(f'FELL after {t:.1f} s,')} {_keep(f'{d:.2f} m from the start')}",
            "timeout": f"{_keep(f'TIME LIMIT {t:.0f} s:')} {_keep(f'{d:.2f} m of {d_exp_m:g} m')}",
            "unstable": _keep(f"SIMULATION UNSTABLE at {t:.1f} s"),
        }.get(outcome.reason, outcome.reason.upper())
        meaning = ["(higher is better;", "below 1:", "it did not reach the finish)"]
    return [head, speed, " ".join([fitness, *map(_keep, meaning)])]


NBSP = "\u00a0"
"""Joins the words of a phrase the end card does not break."""


def _keep(phrase: str) -> str:
    return phrase.replace(" ", NBSP)


@dataclass(frozen=True)
class Card:
    """The end card as laid out: its box (left, top, right, bottom) in pixels and its
    text, wrapped to the box's width."""

    box: tuple[int, int, int, int]
    lines: tuple[str, ...]
    font_px: int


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
    """Writes text, the distance bar and the end card into a frame (Pillow's bundled font).

    At the report's 480 x 270 the text is 16 px and the corner's 14 px.
    """

    def __init__(self, height_px: int) -> None:
        from PIL import ImageFont

        self.size = max(12, height_px // 17)
        self.font = ImageFont.load_default(size=self.size)
        self.small = ImageFont.load_default(size=max(12, int(self.size * 0.88)))
        self.tiny = ImageFont.load_default(size=max(9, int(self.size * 0.7)))
        self.line_px = int(self.size * 1.3)
        self.pad = max(4, self.size // 2)

    def text_top_px(self, lines: int) -> int:
        """Where the picture is free of the top-left text of ``lines`` lines."""
        return self.pad + lines * self.line_px

    def text_bottom_px(self, height_px: int) -> int:
        """Where the corner's text and the bar begin: the picture above is free."""
        return height_px - self.pad - self.size - int(self.small.size * 1.6)

    def _text(self, draw: Any, xy: tuple[int, int], text: str, font: Any, **kw: Any) -> None:
        draw.text(
            xy,
            text,
            font=font,
            fill=(255, 255, 255),
            stroke_width=1 if font.size < 20 else 2,
            stroke_fill=(0, 0, 0),
            **kw,
        )

    def _wrap(self, lines: list[str], width_px: float, font: Any, *, whole: bool) -> list[str]:
        """Each line broken at spaces so that it fits ``width_px``; ``whole``: only
        between phrases (a phrase's words are joined by ``NBSP``)."""
        from PIL import Image, ImageDraw

        draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
        out: list[str] = []
        for line in lines:
            words = line.split(" ") if whole else line.replace(NBSP, " ").split(" ")
            current = words[0]
            for word in words[1:]:
                if draw.textlength(current + " " + word, font=font) <= width_px:
                    current += " " + word
                else:
                    out.append(current)
                    current = word
            out.append(current)
        return out

    def _card_size(self, lines: list[str], font: Any) -> tuple[float, float]:
        from PIL import Image, ImageDraw

        draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
        width = max(draw.textlength(line, font=font) for line in lines)
        return width + 2 * self.pad, len(lines) * int(font.size * 1.3) + self.pad

    def place_card(
        self,
        lines: list[str],
        keep_out: tuple[float, float, float, float] | None,
        width_px: int,
        height_px: int,
        *,
        top_px: int,
    ) -> Card:
        """The end card beside ``keep_out`` (the robot's box on screen): right of it, left
        of it, above or below it, whichever holds the card without touching the box,
        the top-left text or the bar. Its text is wrapped between phrases, at the
        film's size, else smaller, else between any words; where nothing fits (the
        robot fills the picture) it goes top left, in the smallest size.
        """
        bottom_px = self.text_bottom_px(height_px)
        gap = self.pad
        if keep_out is None:
            keep_out = (width_px / 2, height_px / 2, width_px / 2, height_px / 2)
        x0, y0, x1, y1 = keep_out
        regions = [  # (left, top, right, bottom) free of the robot, in order of preference
            (x1 + gap, top_px, width_px - gap, bottom_px),
            (gap, top_px, x0 - gap, bottom_px),
            (gap, top_px, width_px - gap, y0 - gap),
            (gap, y1 + gap, width_px - gap, bottom_px),
        ]
        tiers = ((self.font, True), (self.small, True), (self.small, False), (self.tiny, False))
        for font, whole in tiers:
            for left, top, right, bottom in regions:
                room_w, room_h = right - left, bottom - top
                if room_w < 4 * font.size or room_h < font.size:
                    continue
                wrapped = self._wrap(
                    lines, min(room_w, 0.6 * width_px) - 2 * gap, font, whole=whole
                )
                w, h = self._card_size(wrapped, font)
                if w > room_w or h > room_h:
                    continue
                # beside the robot, at its height (or as near as the region allows)
                cy = min(max(0.5 * (y0 + y1), top + h / 2), bottom - h / 2)
                cx = left + w / 2 if left > x1 else right - w / 2
                if top >= y1 or bottom <= y0:  # above or below: centred on the robot
                    cx = min(max(0.5 * (x0 + x1), left + w / 2), right - w / 2)
                box = (int(cx - w / 2), int(cy - h / 2), int(cx + w / 2), int(cy + h / 2))
                return Card(box, tuple(wrapped), font.size)
        wrapped = self._wrap(lines, 0.6 * width_px, self.tiny, whole=False)
        w, h = self._card_size(wrapped, self.tiny)
        return Card((gap, top_px, int(gap + w), int(top_px + h)), tuple(wrapped), self.tiny.size)

    def draw(
        self,
        frame: np.ndarray,
        lines: list[str],
        *,
        corner: str = "",
        progress: tuple[float, float, float] | None = None,
        card: Card | None = None,
    ) -> np.ndarray:
        """``lines`` top left, ``corner`` bottom right, a bar of ``progress`` = (d, d_exp,
        mark spacing) along the bottom, the end ``card`` on a dark box where it was
        placed."""
        from PIL import Image, ImageDraw

        image = Image.fromarray(frame)
        draw = ImageDraw.Draw(image)
        width, height = image.size
        pad = self.pad
        y = pad
        for line in lines:
            if line:
                self._text(draw, (pad, y), line, self.font)
            y += self.line_px
        bar_top = height - pad - self.size
        if progress is not None:
            d, d_exp, every = progress
            left, right = pad, int(width * 0.45)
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
                draw,
                (right + pad, bar_top - self.small.size // 3),
                f"{d:.2f} m of d_exp = {d_exp:g} m",
                self.small,
            )
        if corner:
            w = draw.textlength(corner, font=self.small)
            y_corner = bar_top - int(self.small.size * 1.5)
            self._text(draw, (int(width - pad - w), y_corner), corner, self.small)
        if card is not None:
            x0, y0, x1, y1 = card.box
            shade = Image.new("RGBA", image.size, (0, 0, 0, 0))
            ImageDraw.Draw(shade).rectangle((x0, y0, x1, y1), fill=(0, 0, 0, 190))
            image = Image.alpha_composite(image.convert("RGBA"), shade).convert("RGB")
            draw = ImageDraw.Draw(image)
            font = next(f for f in (self.font, self.small, self.tiny) if f.size == card.font_px)
            yy = y0 + pad // 2
            for text in card.lines:
                self._text(draw, (x0 + pad, yy), text.replace(NBSP, " "), font)
                yy += int(font.size * 1.3)
        return np.asarray(image)
