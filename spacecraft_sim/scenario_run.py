"""What every scenario kind shares (the spinner's :class:`~spacecraft_sim.scenario.Scenario`, the
tether's and the Agena's): the exchange step on whole nanoseconds, the number of steps, the end of
the run, and a copy with top-level fields replaced and validated again."""

import math
from typing import Any, Self

import yaml


class RunSteps:
    """A mixin of the scenario dataclasses: they give ``step`` and ``duration`` (s), ``raw`` (the
    file's mapping), ``source_text``, ``path`` and :meth:`reload`."""

    step: float
    duration: float
    raw: dict[str, Any]
    source_text: str
    path: str

    @property
    def step_ns(self) -> int:
        return round(self.step * 1e9)

    @property
    def steps(self) -> int:
        """Number of exchange steps (intervals) in the run."""
        return int(math.floor(self.duration * 1e9 / self.step_ns + 1e-9))

    @property
    def end_ns(self) -> int:
        return self.steps * self.step_ns

    @classmethod
    def reload(cls, raw: dict[str, Any], *, source_text: str, path: str) -> Self:
        """Validate ``raw`` as this kind of scenario (the kind's ``from_dict``)."""
        raise NotImplementedError

    def with_overrides(self, **changes: Any) -> Self:
        """A copy with top-level raw fields replaced (re-validated), e.g. ``duration="60 s"``."""
        raw = dict(self.raw)
        raw.update(changes)
        # The text kept (and stored in bags) is what actually runs: the overrides are in it.
        text = yaml.safe_dump(raw, sort_keys=False) if changes else self.source_text
        return self.reload(raw, source_text=text, path=self.path)
