"""The six ant-colony variants as rule sets, and the colony budgets (spec §8).

Every variant runs the same construction loop (:mod:`imipath.search.colony`); a variant
is a :class:`VariantRules`: its parameters, its initial pheromone, its choice rule, its deposit
rule and whether ants' paths are smoothed. The rules and where each one comes from are listed in
``docs/aco.md``. Symbols: ``alpha`` weighs the pheromone ``tau``, ``beta`` the heuristic ``eta``,
``rho`` is the evaporation rate, ``Q`` the deposit constant.

Parameters (spec §8): AS, EAS and MMAS use the paper supplement's ``alpha = 0.1``, ``beta = 3``,
``Q = 20`` with ``rho`` drawn per instance from :data:`RHO_RANGE` (``rho=None`` in the rules);
MMAS2020 the same with its paper's ``rho = 0.1``; IHMACO and PFACO their own papers' or code's
values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from imipath.errors import ConfigError

VARIANTS: tuple[str, ...] = ("as", "eas", "mmas", "mmas2020", "ihmaco", "pfaco")
"""Variant names, in the order of their integer codes in the compiled engine."""

BUDGETS: dict[str, tuple[int, int]] = {"light": (15, 10), "full": (30, 20)}
"""Budget name -> (ants per iteration ``m``, iterations ``NC``), per colony (per replan)."""

HEURISTIC_MODES: tuple[str, ...] = ("step", "goal")
"""``eta``: ``"step"`` = ``eta_ij = 1 / d_ij``, the step length (the paper, default);
``"goal"`` = ``1 / (octile(j, goal) + 1)`` (an option)."""

DEFAULT_HEURISTIC = "step"
"""The ``eta`` mode of every variant unless asked otherwise."""

RHO_RANGE: tuple[float, float] = (0.1, 0.4)
"""The supplement's evaporation range: ``rho ~ U[0.1, 0.4)``, drawn once per instance."""

PFACO_DEPOSITS = 50
"""PFACO's elite deposits per iteration (the authors' code: each elite path twice, padded)."""

CHOICES: dict[str, int] = {"roulette": 0, "pseudo_random": 1, "reservoir": 2}
"""How an ant picks its next cell from the weights, mapped to the engine's integer codes."""

DEPOSITS: dict[str, int] = {"all": 0, "elitist": 1, "mmas": 2, "ihmaco": 3, "pfaco": 4}
"""Who deposits how much, mapped to the engine's integer codes."""

INITS: tuple[str, ...] = ("uniform", "tau_max", "ellipse", "pfaco")
"""Initial pheromone rules (see :func:`imipath.search.colony.initial_pheromone`)."""


@dataclass(frozen=True, kw_only=True)
class VariantRules:
    """One variant's rules and parameters.

    Attributes:
        name: variant name, one of :data:`VARIANTS`.
        alpha: exponent of the pheromone ``tau`` in the transition weight.
        beta: exponent of the heuristic ``eta``.
        rho: evaporation rate per iteration, in ``(0, 1)`` (IHMACO: at the first iteration);
            ``None`` = drawn per instance from :data:`RHO_RANGE` (:func:`draw_rho`).
        rho_end: evaporation rate at the last iteration (IHMACO grows it linearly); equal to
            ``rho`` elsewhere.
        q: deposit constant ``Q``.
        choice: ``"roulette"`` (sample proportionally to the weights), ``"pseudo_random"`` (take
            the heaviest move with probability ``q0``, else roulette) or ``"reservoir"``
            (weighted reservoir sampling: the same distribution as roulette, one key per move).
        q0: greedy probability of ``"pseudo_random"`` at the first iteration.
        q0_end: greedy probability at the last iteration (linear in between).
        deposit: ``"all"`` (AS: every ant ``Q / L_k``), ``"elitist"`` (AS plus the best-so-far
            path ``e * Q / L_best``), ``"mmas"`` (one path deposits ``Q / L``, then ``tau`` is
            clamped to ``[tau_min, tau_max]``), ``"ihmaco"`` (every ant ``Q / (0.5 L_k + turns_k)``)
            or ``"pfaco"`` (every ant ``Q L_best / (L_k + turns_k)``, plus the elite list).
        elite: EAS: the weight ``e`` of the best-so-far deposit; PFACO: the size of the elite list
            of best-so-far paths (each deposits twice per iteration, padded to
            :data:`PFACO_DEPOSITS` deposits with the list's longest path).
        p_best: MMAS: probability of building the best path at convergence, sets ``tau_min``.
        best_every: MMAS: the best-so-far path deposits instead of the iteration-best one every
            ``best_every`` iterations (0 = never: iteration-best only).
        straight_bonus: factor on the weight of a move that continues the previous direction
            (``T`` of PFACO, the x2 of IHMACO); 1 = none.
        direction: IHMACO's direction factor ``(2 + cos theta) / 3`` in the weight, ``theta`` the
            angle between the move and the direction to the goal.
        init: initial pheromone rule, one of :data:`INITS`.
        smooth: remove 90 and 45 degree zig-zag corners from every ant's path where the
            shortcut is a legal move (PFACO).
    """

    name: str
    alpha: float = 1.0
    beta: float = 3.0
    rho: float | None = None
    rho_end: float | None = None
    q: float = 1.0
    choice: str = "roulette"
    q0: float = 0.0
    q0_end: float | None = None
    deposit: str = "all"
    elite: float = 0.0
    p_best: float = 0.05
    best_every: int = 0
    straight_bonus: float = 1.0
    direction: bool = False
    init: str = "uniform"
    smooth: bool = False

    def __post_init__(self) -> None:
        if self.name not in VARIANTS:
            raise ConfigError(f"variant must be one of {', '.join(VARIANTS)}; got {self.name!r}")
        rates: list[tuple[str, float, float, float]] = []
        if self.rho is not None:
            rates.append(("rho", self.rho, 0.0, 1.0))
        if self.rho_end is not None:
            rates.append(("rho_end", self.rho_end, 0.0, 1.0))
        for field, value, lo, hi in (
            *rates,
            ("q0", self.q0, -1e-12, 1.0 + 1e-12),
            ("q0_end", self.q0_end_value, -1e-12, 1.0 + 1e-12),
            ("p_best", self.p_best, 0.0, 1.0),
        ):
            if not lo < value < hi:
                raise ConfigError(f"{self.name}: {field} must lie in ({lo:g}, {hi:g}), got {value}")
        if self.alpha < 0 or self.beta < 0 or self.q <= 0 or self.straight_bonus <= 0:
            raise ConfigError(f"{self.name}: alpha, beta >= 0 and q, straight_bonus > 0 needed")
        if self.choice not in CHOICES:
            raise ConfigError(f"{self.name}: choice must be one of {', '.join(CHOICES)}")
        if self.deposit not in DEPOSITS:
            raise ConfigError(f"{self.name}: deposit must be one of {', '.join(DEPOSITS)}")
        if self.init not in INITS:
            raise ConfigError(f"{self.name}: init must be one of {', '.join(INITS)}")

    @property
    def rho_value(self) -> float:
        """``rho``; raises :class:`ConfigError` while it is still to be drawn (:func:`draw_rho`)."""
        if self.rho is None:
            raise ConfigError(f"{self.name}: rho is drawn per instance; call draw_rho first")
        return self.rho

    @property
    def rho_end_value(self) -> float:
        """``rho_end``, or ``rho`` when unset."""
        return self.rho_value if self.rho_end is None else self.rho_end

    @property
    def q0_end_value(self) -> float:
        """``q0_end``, or ``q0`` when unset."""
        return self.q0 if self.q0_end is None else self.q0_end

    def packed(self) -> np.ndarray:
        """The numeric parameters as the engine reads them, ``(12,)`` float64 (see ``engine``)."""
        return np.array(
            [
                self.alpha,
                self.rho_value,
                self.rho_end_value,
                self.q,
                self.q0,
                self.q0_end_value,
                self.elite,
                self.p_best,
                float(self.best_every),
                self.straight_bonus,
                float(CHOICES[self.choice]),
                float(DEPOSITS[self.deposit]),
            ],
            dtype=np.float64,
        )


RULES: dict[str, VariantRules] = {
    # Ant System (Dorigo): every ant deposits Q / L; the supplement's alpha, beta, Q, drawn rho.
    "as": VariantRules(name="as", alpha=0.1, beta=3.0, q=20.0),
    # Elitist AS: AS plus e * Q / L_best on the best-so-far path each iteration (e = 5 ours).
    "eas": VariantRules(name="eas", alpha=0.1, beta=3.0, q=20.0, deposit="elitist", elite=5.0),
    # MAX-MIN AS (Stuetzle & Hoos): one path deposits, tau in [tau_min, tau_max], start at tau_max.
    "mmas": VariantRules(
        name="mmas",
        alpha=0.1,
        beta=3.0,
        q=20.0,
        deposit="mmas",
        p_best=0.05,
        best_every=5,
        init="tau_max",
    ),
    # MMAS as implemented by Skinderowicz (2020): p_best 0.01, rho 0.1 (its paper), iteration-best
    # deposit, bounds recomputed at each new best, weighted reservoir sampling.
    "mmas2020": VariantRules(
        name="mmas2020",
        alpha=0.1,
        beta=3.0,
        rho=0.1,
        q=20.0,
        deposit="mmas",
        p_best=0.01,
        choice="reservoir",
        init="tau_max",
    ),
    # IHMACO (Liu, Wu, Xiao et al., KBS 2023): ellipse initial pheromone, direction factor, x2
    # straight bonus, q0 and rho growing over the iterations, deposit Q / (0.5 L + turns).
    "ihmaco": VariantRules(
        name="ihmaco",
        alpha=1.0,
        beta=7.0,
        rho=0.1,
        rho_end=0.4,
        q=2.5,
        choice="pseudo_random",
        q0=0.2,
        q0_end=0.8,
        deposit="ihmaco",
        straight_bonus=2.0,
        direction=True,
        init="ellipse",
    ),
    # PFACO (the authors' expertACO.py, spec §8): targeted initial pheromone, tau * eta^3 * T,
    # greedy with probability 0.4, path smoothing, deposit Q L_best / (L + turns) by every ant and
    # by an elite list of up to 25 best-so-far paths (50 deposits), Q = 2, rho = 0.2.
    "pfaco": VariantRules(
        name="pfaco",
        alpha=1.0,
        beta=3.0,
        rho=0.2,
        q=2.0,
        choice="pseudo_random",
        q0=0.4,
        deposit="pfaco",
        elite=25.0,
        straight_bonus=2.0,
        init="pfaco",
        smooth=True,
    ),
}
"""The default rules of each variant."""


def variant_rules(variant: str) -> VariantRules:
    """The default rules of ``variant``.

    Raises:
        ConfigError: an unknown variant (the message lists the known ones).
    """
    try:
        return RULES[variant]
    except KeyError:
        raise ConfigError(
            f"unknown ant-colony variant {variant!r}; choose one of: {', '.join(VARIANTS)}"
        ) from None


def draw_rho(rules: VariantRules, rng: np.random.Generator) -> VariantRules:
    """``rules`` with ``rho`` drawn from :data:`RHO_RANGE` when it is ``None``; else unchanged.

    Draws one float from ``rng`` only when a draw is needed.
    """
    if rules.rho is not None:
        return rules
    lo, hi = RHO_RANGE
    return dataclasses.replace(rules, rho=float(rng.uniform(lo, hi)))


def with_rho(rules: VariantRules, rho: float | None) -> VariantRules:
    """``rules`` with a fixed evaporation rate ``rho`` (constant: IHMACO's schedule is dropped).

    ``None`` leaves the variant's own rule.

    Raises:
        ConfigError: ``rho`` outside ``(0, 1)``.
    """
    if rho is None:
        return rules
    if isinstance(rho, bool) or not isinstance(rho, int | float):
        raise ConfigError(f"rho must be None or a number in (0, 1), got {rho!r}")
    return dataclasses.replace(rules, rho=float(rho), rho_end=None)


def budget_size(budget: str) -> tuple[int, int]:
    """``(ants, iterations)`` of a budget name.

    Raises:
        ConfigError: an unknown budget.
    """
    try:
        return BUDGETS[budget]
    except KeyError:
        raise ConfigError(
            f"unknown colony budget {budget!r}; choose one of: {', '.join(BUDGETS)}"
        ) from None


__all__ = [
    "BUDGETS",
    "CHOICES",
    "DEFAULT_HEURISTIC",
    "DEPOSITS",
    "HEURISTIC_MODES",
    "INITS",
    "PFACO_DEPOSITS",
    "RHO_RANGE",
    "RULES",
    "VARIANTS",
    "VariantRules",
    "budget_size",
    "draw_rho",
    "variant_rules",
    "with_rho",
]
