"""``BehaviorDiagram``: a recognised task as a sequence of behaviors with their time spans.

    >>> diagram = BehaviorDiagram.from_labels(t, final_labels, task="household")
    >>> diagram.sequence            # ['stand-still', 'force-following', 'plane-move', ...]
    >>> diagram.to_xml("household.xml"); BehaviorDiagram.from_xml("household.xml")
    >>> diagram.plot("household.png", t, demonstrated=labels, raw=raw, final=final)

The XML is in the family of the behavior database of the graphical-programming paper
(``<BEHAVIORS>`` of ``<BEHAVIOR>`` elements with ``<VARIABLES>``, ``<PRECOND>``, ``<EFFECT>``):
the task is one ``<BEHAVIOR>`` whose ``<SEQUENCE>`` holds one ``<BEHAVIOR>`` per segment, with
its start and end time and its conditions::

    <BEHAVIORS format="repertoire.diagram/1" software="robot-repertoire 0.1.0" command="...">
      <BEHAVIOR name="household" type="sequence">
        <VARIABLES />
        <PRECOND>stand-still</PRECOND>
        <EFFECT>stand-still</EFFECT>
        <SEQUENCE>
          <BEHAVIOR name="stand-still" index="0" start="0.0" end="1.48">
            <CONDITION name="confidence" value="0.98" />
          </BEHAVIOR>
          ...
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import defusedxml
import defusedxml.ElementTree as DET
import numpy as np

from repertoire.errors import DiagramError, ParameterError
from repertoire.files import atomic_path, provenance, write_text
from repertoire.validation import MAX_SHOWN_CHARS, parse_json, read_bytes, shown

FORMAT = "repertoire.diagram/1"
#: Largest diagram file read (16 MiB): a diagram of a whole task is a few KB.
MAX_DIAGRAM_BYTES = 16 * 1024 * 1024
#: Switching conditions that are amounts, times, distances or flags: each must be >= 0 (a
#: negative duration or force would end a segment at once or never). ``goal`` must be one of
#: the goal codes; every other condition (``grasp_offset.*``, ``param.*``) only finite.
NON_NEGATIVE_CONDITIONS = frozenset(
    {
        "duration",
        "confidence",
        "grasped",
        "close_distance",
        "contact_force",
        "stall_time",
        "stall_speed",
        "handle_angle",
        "unlatched",
        "door_angle",
        "wiped",
        "retreat",
    }
)
#: The values ``conditions["goal"]`` may take (``switching.GOAL_NONE``, ``_HANDLE``, ``_PANE``).
GOAL_CODES = (0.0, 1.0, 2.0)


@dataclass(frozen=True)
class DiagramSegment:
    """One behavior of the diagram, active from ``start`` to ``end`` [s]."""

    label: str
    start: float
    end: float
    conditions: dict[str, float] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Length of the segment [s]."""
        return self.end - self.start


@dataclass
class BehaviorDiagram:
    """The sequence of behaviors a demonstration is made of, executable as a template."""

    segments: list[DiagramSegment]
    task: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def sequence(self) -> list[str]:
        """The behavior labels in order (consecutive segments always differ)."""
        return [s.label for s in self.segments]

    def __len__(self) -> int:
        return len(self.segments)

    @classmethod
    def from_labels(
        cls,
        t: Sequence[float] | np.ndarray,
        labels: Sequence[str] | np.ndarray,
        task: str | None = None,
    ) -> BehaviorDiagram:
        """Collapse per-sample labels into segments; a segment ends where the next starts."""
        t = np.asarray(t, dtype=float)
        labels = np.asarray(labels).astype(str)
        if len(t) != len(labels):
            raise ParameterError(
                f"t has {len(t)} samples but labels {len(labels)}; pass one label per sample"
            )
        if len(t) == 0:
            return cls([], task)
        change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
        starts = np.concatenate([[0], change])
        step = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
        ends_t = np.concatenate([t[change], [t[-1] + step]])
        segments = [
            DiagramSegment(str(labels[s]), float(t[s]), float(e))
            for s, e in zip(starts, ends_t, strict=True)
        ]
        return cls(segments, task)

    def without_pauses(self, max_pause: float, pause: str = "stand-still") -> BehaviorDiagram:
        """The diagram with every short ``pause`` between two segments of one behavior removed.

        A teacher who hesitates for a moment while dragging the arm does not start a new
        task step: a ``pause`` segment shorter than ``max_pause`` [s] with the same behavior on
        both sides is joined with them into one segment (the first one's conditions are kept,
        the end is the last one's). Pauses at the start or end, or between different
        behaviors, stay: there they are steps of the task.
        """
        if max_pause < 0:
            raise ParameterError(f"max_pause must be >= 0 s, got {max_pause!r}")
        merged: list[DiagramSegment] = []
        k = 0
        segments = self.segments
        while k < len(segments):
            current = segments[k]
            while (
                k + 2 < len(segments)
                and segments[k + 1].label == pause
                and segments[k + 1].duration < max_pause
                and segments[k + 2].label == current.label
            ):
                current = dataclasses.replace(current, end=segments[k + 2].end)
                k += 2
            merged.append(current)
            k += 1
        return BehaviorDiagram(merged, self.task, dict(self.meta))

    def labels_at(self, t: Sequence[float] | np.ndarray) -> np.ndarray:
        """The behavior active at each time (the last segment holds past its end)."""
        t = np.asarray(t, dtype=float)
        if not self.segments:
            return np.full(len(t), "", dtype=object)
        starts = np.array([s.start for s in self.segments])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
        return np.array(self.sequence, dtype=object)[index]

    # -- XML -------------------------------------------------------------------------------------
    def to_element(self) -> ET.Element:
        """The diagram as a ``<BEHAVIORS>`` element of the behavior-database family."""
        root = ET.Element("BEHAVIORS", {"format": FORMAT, **provenance()})
        task = ET.SubElement(
            root, "BEHAVIOR", {"name": self.task or "demonstrated-task", "type": "sequence"}
        )
        ET.SubElement(task, "VARIABLES")
        ET.SubElement(task, "PRECOND").text = self.sequence[0] if self.segments else ""
        ET.SubElement(task, "EFFECT").text = self.sequence[-1] if self.segments else ""
        if self.meta:
            ET.SubElement(task, "META").text = json.dumps(self.meta, default=str)
        sequence = ET.SubElement(task, "SEQUENCE")
        for k, segment in enumerate(self.segments):
            node = ET.SubElement(
                sequence,
                "BEHAVIOR",
                {
                    "name": segment.label,
                    "index": str(k),
                    "start": repr(float(segment.start)),
                    "end": repr(float(segment.end)),
                },
            )
            for name, value in segment.conditions.items():
                ET.SubElement(node, "CONDITION", {"name": str(name), "value": repr(float(value))})
        ET.indent(root)
        return root

    def to_xml(self, path: str | os.PathLike[str]) -> Path:
        """Write the diagram as XML, atomically."""
        text = ET.tostring(self.to_element(), encoding="unicode", xml_declaration=True)
        return write_text(path, text + "\n")

    @classmethod
    def from_xml(cls, path: str | os.PathLike[str]) -> BehaviorDiagram:
        """Read a diagram written by ``to_xml``; DiagramError names what is wrong."""
        path = Path(path)
        data = read_bytes(
            path,
            what="behavior diagram",
            error=DiagramError,
            limit=MAX_DIAGRAM_BYTES,
            hint="write one with BehaviorDiagram.to_xml",
        )
        fix = "re-write it with BehaviorDiagram.to_xml"
        try:
            root = DET.fromstring(data, forbid_dtd=True)
        except ET.ParseError as err:
            raise DiagramError(
                f"{path} is not well-formed XML ({str(err)[:MAX_SHOWN_CHARS]}); {fix}"
            ) from None
        except defusedxml.DefusedXmlException as err:
            raise DiagramError(
                f"{path}: refused {type(err).__name__} (DTDs and entities are not allowed; "
                f"remove the DOCTYPE); {fix}"
            ) from None
        except LookupError as err:
            raise DiagramError(
                f"{path} declares an encoding Python does not know ({str(err)[:MAX_SHOWN_CHARS]}); "
                f'save it as UTF-8 with <?xml version="1.0" encoding="UTF-8"?>'
            ) from None
        except (ValueError, UnicodeError, RecursionError) as err:
            raise DiagramError(
                f"{path} is not readable XML ({type(err).__name__}); {fix}"
            ) from None
        task = root.find("BEHAVIOR") if root.tag == "BEHAVIORS" else None
        sequence = task.find("SEQUENCE") if task is not None else None
        if task is None or sequence is None:
            raise DiagramError(
                f"{path} is not a behavior diagram (no <BEHAVIORS><BEHAVIOR><SEQUENCE>); {fix}"
            )
        segments = []
        for k, node in enumerate(sequence.findall("BEHAVIOR")):
            name = node.get("name")
            try:
                start, end = float(node.get("start", "")), float(node.get("end", ""))
                conditions = {
                    c.get("name", ""): float(c.get("value", "")) for c in node.findall("CONDITION")
                }
            except (ValueError, OverflowError):
                raise DiagramError(
                    f"{path}: segment {k} has a start, end or condition value "
                    "that is not a number; fix or re-write the file"
                ) from None
            if not name or not (math.isfinite(start) and math.isfinite(end)) or end < start:
                raise DiagramError(
                    f"{path}: segment {k} needs a name and finite start <= end; "
                    "fix or re-write the file"
                )
            _check_conditions(conditions, f"{path}: segment {k} ({shown(name)})")
            segments.append(DiagramSegment(name, start, end, conditions))
        meta_node = task.find("META")
        meta: dict[str, Any] = {}
        if meta_node is not None and meta_node.text:
            meta = parse_json(
                meta_node.text,
                source=f"{path}: <META>",
                error=DiagramError,
                hint="fix or re-write the file",
            )
            if not isinstance(meta, dict):
                raise DiagramError(
                    f"{path}: <META> must be a JSON object, got {shown(meta)}; fix or re-write "
                    "the file"
                )
            labels = meta.get("labels")
            if labels is not None and not (
                isinstance(labels, list) and all(isinstance(v, str) for v in labels)
            ):
                raise DiagramError(
                    f"{path}: <META> labels must be a list of behavior names, got "
                    f"{shown(labels)}; fix or re-write the file"
                )
        name = task.get("name")
        return cls(segments, None if name == "demonstrated-task" else name, meta)

    # -- figure ----------------------------------------------------------------------------------
    def plot(
        self,
        path: str | os.PathLike[str],
        t: Sequence[float] | np.ndarray,
        demonstrated: Sequence[str] | np.ndarray | None = None,
        raw: Sequence[str] | np.ndarray | None = None,
        final: Sequence[str] | np.ndarray | None = None,
        labels: Sequence[str] | None = None,
    ) -> Path:
        """Draw like the paper's Fig. 3: demonstrated, raw and final behavior index over time.

        Behavior k is B<k> in ``labels`` order, else the recognizer's label order kept in the
        diagram's metadata (the training data's, which for the paper's tasks is its B1-B6).
        """
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        t = np.asarray(t, dtype=float)
        if final is None:
            final = self.labels_at(t)
        rows = [
            (title, np.asarray(v).astype(str))
            for title, v in (
                ("demonstrated behavior", demonstrated),
                ("raw classification", raw),
                ("final classification", final),
            )
            if v is not None
        ]
        if labels is None:
            labels = self.meta.get("labels")
        order = list(labels) if labels is not None else []
        for _, values in rows:
            order += [v for v in dict.fromkeys(values) if v not in order]
        index = {name: k + 1 for k, name in enumerate(order)}
        fig, axes = plt.subplots(
            len(rows), 1, figsize=(10, 1.9 * len(rows) + 0.6), sharex=True, squeeze=False
        )
        for ax, (title, values) in zip(axes[:, 0], rows, strict=True):
            ax.step(t, [index[v] for v in values], where="post", lw=1.2)
            ax.set_title(title, fontsize=9)
            ax.set_yticks(range(1, len(order) + 1))
            ax.set_yticklabels([f"B{k} {n}" for k, n in enumerate(order, 1)], fontsize=7)
            ax.set_ylim(0.5, len(order) + 0.5)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("t [s]")
        fig.suptitle(f"behavior recognition{': ' + self.task if self.task else ''}", fontsize=10)
        fig.tight_layout()
        path = Path(path)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        return path


def _check_conditions(conditions: dict[str, float], where: str) -> None:
    """Refuse switching conditions an executor could not run: each must be a finite number,
    the amounts of ``NON_NEGATIVE_CONDITIONS`` >= 0 and ``goal`` one of ``GOAL_CODES``."""
    for name, value in conditions.items():
        if not name:
            raise DiagramError(f"{where}: a <CONDITION> has no name; fix or re-write the file")
        if not math.isfinite(value):
            raise DiagramError(
                f"{where}: condition {shown(name)} is {value}, it must be a finite number; fix "
                "it or learn the conditions again (repertoire recognize --diagram)"
            )
        if name in NON_NEGATIVE_CONDITIONS and value < 0:
            raise DiagramError(
                f"{where}: condition {name!r} is {value:g}, it must be >= 0; fix it or learn "
                "the conditions again (repertoire recognize --diagram)"
            )
        if name == "goal" and value not in GOAL_CODES:
            raise DiagramError(
                f"{where}: condition 'goal' is {value:g}, it must be one of 0 (none), 1 (the "
                "handle) or 2 (the pane); fix it or learn the conditions again"
            )


def segment_edit_distance(
    a: BehaviorDiagram | Sequence[str], b: BehaviorDiagram | Sequence[str]
) -> int:
    """Levenshtein distance between two behavior sequences (insert, delete, substitute)."""
    x = a.sequence if isinstance(a, BehaviorDiagram) else list(a)
    y = b.sequence if isinstance(b, BehaviorDiagram) else list(b)
    previous = list(range(len(y) + 1))
    for i, xi in enumerate(x, 1):
        current = [i]
        for j, yj in enumerate(y, 1):
            current.append(min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (xi != yj)))
        previous = current
    return previous[-1]
