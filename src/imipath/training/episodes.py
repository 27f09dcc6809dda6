"""What training needs of a planner: one closed-loop episode of the learner, passed in.

DAgger (:mod:`imipath.training.dagger`) rolls the learner out on fresh training maps, and the
closed-loop validation (:func:`imipath.training.validate.closed_loop`) runs it on held-out maps.
Both run the learner's planner, which lives in a lower layer this package does not import: the
caller (the command line, the ablation runs) passes a :data:`LearnerEpisode`, a function that
runs one episode of a prior under the benchmark's view, and the training code reads the result
through :class:`EpisodeResult`. :func:`imipath.planners.stapnet.learner_episode` (the ``stapnet``
planner's decision rule through :func:`imipath.planners.engine.online.run_episode`) is the one the
command line uses.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

from imipath.errors import ConfigError
from imipath.grid.core import Cell


class EpisodeResult(Protocol):
    """What the training code reads of an episode (a
    :class:`~imipath.planners.engine.result.PlanResult` is one)."""

    @property
    def solved(self) -> bool:
        """Whether the agent reached the goal."""
        ...

    @property
    def path(self) -> Sequence[Cell]:
        """The executed trajectory, start first."""
        ...

    @property
    def length(self) -> float:
        """Sum of the step costs along ``path``."""
        ...

    @property
    def steps(self) -> int:
        """Moves executed."""
        ...


LearnerEpisode = Callable[..., EpisodeResult]
"""One closed-loop episode of a learner: ``episode(prior, grid, start, goal, *, memory="none",
max_steps=None, corner_cutting=False, record=None) -> EpisodeResult``.

- ``prior``: the learner; its encoder builds the observations, its ``fov`` is the view.
- ``grid``: ``(H, W)`` bool, True = blocked (the true map); ``start``, ``goal``: cells.
- ``memory``: the knowledge mode of the online loop; ``max_steps``: move budget (``None``: the
  loop's default); ``corner_cutting``: the diagonal-move rule.
- ``record``: when given, every observation ``(4, W, W)`` the learner decided on is appended to
  it, in order.

:func:`imipath.planners.stapnet.learner_episode` is the one the command line passes."""


def require_episode(episode: LearnerEpisode | None, what: str) -> LearnerEpisode:
    """``episode``, or a :class:`~imipath.errors.ConfigError` saying ``what`` needs one.

    Raises:
        ConfigError: ``episode`` is None.
    """
    if episode is None:
        raise ConfigError(
            f"{what} runs the learner in closed loop: pass episode=, e.g. "
            "imipath.planners.stapnet.learner_episode"
        )
    return episode


__all__ = ["EpisodeResult", "LearnerEpisode", "require_episode"]
