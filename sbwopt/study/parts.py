"""The design space's parts: selected ids checked against the catalogues, ad-hoc springs."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .._suggest import closest_first
from .._validation import excerpt
from ..catalog import Catalog
from ..components import DIRECT_ID, Motor, MRBrake, Spring, Transmission
from .errors import StudyError, locate
from .schema import KINDS, SINGULAR, TRANSMISSION_KEYS, StudyConfig, spring_id_for_rate

__all__ = ["resolve_parts", "ResolvedParts", "PartOption"]

#: most ids listed in an "unknown id" message
_MAX_LISTED = 20


def _listing(word: str, known: Sequence[str]) -> str:
    ordered = closest_first(word, known)
    shown = ", ".join(ordered[:_MAX_LISTED])
    if len(ordered) > _MAX_LISTED:
        shown += f", ... and {len(ordered) - _MAX_LISTED} more"
    return shown


def _resolve_kind(
    kind: str, selection: str | tuple[str, ...], catalog: Catalog, shown: str
) -> list[str]:
    """The ids a selection key (``springs``, ..., ``brake_transmissions``) resolves to.

    For the transmission keys the built-in ``direct`` is left out of the result
    (it is always an option) but may be listed.
    """
    transmission = kind in TRANSMISSION_KEYS
    plural = "transmissions" if transmission else kind
    table: Mapping[str, Any] = getattr(catalog, plural)
    # the catalogue's own entries, for "all" and for the listings of messages
    loaded = [cid for cid in table if not (transmission and cid == DIRECT_ID)]
    if selection == "all":
        return loaded
    if selection == "none":
        return []
    singular = SINGULAR[kind]
    for index, cid in enumerate(selection):
        if cid in table:
            continue
        where = locate(shown, ("design_space", kind, index))
        files = ", ".join(catalog.files)
        known = [DIRECT_ID, *loaded] if transmission else loaded
        if cid in catalog:
            other = catalog.get(cid).kind
            raise StudyError(
                f"{excerpt(cid)} is a {other}, not a {singular}",
                where,
                f"list it under design_space.{other}s"
                + (f"; known {plural}: {_listing(cid, known)}" if known else ""),
            )
        if not known:
            raise StudyError(
                f"unknown {singular} id {excerpt(cid)}",
                where,
                f"the catalogues ({files}) have no {plural}",
            )
        raise StudyError(
            f"unknown {singular} id {excerpt(cid)}",
            where,
            f"known {plural} in {files}: {_listing(cid, known)}",
        )
    return [cid for cid in selection if cid != DIRECT_ID]


def _adhoc_springs(config: StudyConfig, catalog: Catalog, shown: str) -> list[Spring]:
    springs = []
    for index, rate in enumerate(config.design_space.spring_rates_nm_per_rad):
        sid = spring_id_for_rate(rate)
        if sid in catalog:
            raise StudyError(
                f"the ad-hoc spring id {sid!r} is already a catalogue id "
                f"({catalog.location_of(sid)})",
                locate(shown, ("design_space", "spring_rates_nm_per_rad", index)),
                "list that spring by its id under design_space.springs instead",
            )
        springs.append(
            Spring(
                id=sid,
                rate_nm_per_rad=rate,
                mass_kg=0.0,
                cost_usd=0.0,
                notes=f"from spring_rates_nm_per_rad in {shown}; mass and cost unknown (0)",
            )
        )
    return springs


def _empty_reason(kind: str, selection: str | tuple[str, ...], rates: int) -> str:
    if selection == "none":
        text = f"{kind}: none"
    elif selection == "all":
        text = f"{kind}: all, but the catalogues have no {kind}"
    else:
        text = f"{kind}: []"
    if kind == "springs" and rates == 0 and selection != "none":
        text += " and no spring_rates_nm_per_rad"
    return text


@dataclass(frozen=True)
class PartOption:
    """One choice of a kind as far as the sums of cost and mass go: a part, or a part and the
    transmission it drives the handwheel through.

    Attributes
    ----------
    id : str
        The part's id, written ``<part id>@<transmission id>`` behind a transmission.
    cost_usd, mass_kg : float
        The part's cost and mass plus the transmission's.
    """

    id: str
    cost_usd: float
    mass_kg: float


@dataclass(frozen=True)
class ResolvedParts:
    """The parts a design space chooses from (the absent part and ``direct`` not listed).

    Attributes
    ----------
    springs, brakes, motors : tuple
        The parts of each kind, in catalogue order for ``all``, else in the
        order listed; ``springs`` ends with the ad-hoc ``rate-<k>`` springs.
    transmissions, brake_transmissions : tuple of Transmission
        The selected transmissions of motors and of brakes (``direct`` is
        always an option besides these).
    envelope_excluded : tuple of (str, str)
        The motors and brakes ``design_space.envelope`` left out: (id, why).
    """

    springs: tuple[Spring, ...]
    brakes: tuple[MRBrake, ...]
    motors: tuple[Motor, ...]
    transmissions: tuple[Transmission, ...]
    brake_transmissions: tuple[Transmission, ...]
    envelope_excluded: tuple[tuple[str, str], ...] = ()

    def motor_transmissions(self, motor: Motor) -> tuple[Transmission, ...]:
        """The selected transmissions that fit ``motor`` (``direct`` not listed)."""
        return tuple(t for t in self.transmissions if t.fits(motor.id))

    def options(self) -> tuple[tuple[PartOption, ...], ...]:
        """Per kind (springs, brakes, motors), every choice but the absent one, with its
        transmission's cost and mass added: what the cost and mass bounds are checked on."""

        def priced(part: Any, trans: Transmission | None) -> PartOption:
            if trans is None:
                return PartOption(part.id, part.cost_usd, part.mass_kg)
            return PartOption(
                f"{part.id}@{trans.id}",
                part.cost_usd + trans.cost_usd,
                part.mass_kg + trans.mass_kg,
            )

        springs = tuple(priced(s, None) for s in self.springs)
        brakes = tuple(
            priced(b, t) for b in self.brakes for t in (None, *self.brake_transmissions)
        )
        motors = tuple(
            priced(m, t) for m in self.motors for t in (None, *self.motor_transmissions(m))
        )
        return springs, brakes, motors


def _fits_envelope(
    config: StudyConfig, parts: Sequence[Any], kind: str, shown: str
) -> tuple[list[Any], list[tuple[str, str]]]:
    """The parts that fit ``design_space.envelope`` and the (id, reason) of those left out."""
    env = config.design_space.envelope
    if env is None:
        return list(parts), []
    limits = [
        (name, limit)
        for name, limit in (("diameter_mm", env.max_diameter_mm), ("length_mm", env.max_length_mm))
        if limit is not None
    ]
    unknown = [p.id for p in parts if any(getattr(p, name) is None for name, _ in limits)]
    if unknown and env.unknown is None:
        names = " or ".join(name for name, _ in limits)
        shown_ids = ", ".join(excerpt(i) for i in unknown[:_MAX_LISTED])
        more = f", ... and {len(unknown) - _MAX_LISTED} more" if len(unknown) > _MAX_LISTED else ""
        raise StudyError(
            f"the envelope limits {names}, but {len(unknown)} selected {kind} have no "
            f"{names} in the catalogue: {shown_ids}{more}",
            locate(shown, ("design_space", "envelope")),
            "add the dimension to those entries, or set envelope.unknown: keep (count them "
            "as fitting) or envelope.unknown: drop (leave them out)",
        )
    kept, out = [], []
    for part in parts:
        why = None
        for name, limit in limits:
            value = getattr(part, name)
            if value is None:
                if env.unknown == "drop":
                    why = f"no {name} (envelope.unknown: drop)"
                    break
                continue
            if value > limit:
                why = f"{name} {value:g} > {limit:g}"
                break
        if why is None:
            kept.append(part)
        else:
            out.append((part.id, why))
    return kept, out


def resolve_parts(config: StudyConfig, catalog: Catalog, shown: str) -> ResolvedParts:
    """The parts and transmissions a design space chooses from.

    Raises
    ------
    StudyError
        For an unknown id, an id of another kind, an ad-hoc spring id that is a
        catalogue id, a part without a dimension the envelope limits (unless
        ``envelope.unknown`` says what to do), or a design space without any design.
    """
    space = config.design_space
    ids = {
        kind: _resolve_kind(kind, getattr(space, kind), catalog, shown)
        for kind in (*KINDS, *TRANSMISSION_KEYS)
    }
    adhoc = _adhoc_springs(config, catalog, shown)
    springs = tuple([catalog.spring(i) for i in ids["springs"]] + adhoc)
    brakes_in, left_b = _fits_envelope(
        config, [catalog.brake(i) for i in ids["brakes"]], "brakes", shown
    )
    motors_in, left_m = _fits_envelope(
        config, [catalog.motor(i) for i in ids["motors"]], "motors", shown
    )
    brakes, motors = tuple(brakes_in), tuple(motors_in)
    if not (springs or brakes or motors):
        reasons = "; ".join(_empty_reason(k, getattr(space, k), len(adhoc)) for k in KINDS)
        if left_b or left_m:
            reasons += f"; the envelope leaves out {len(left_b) + len(left_m)} parts"
        raise StudyError(
            f"the design space has no design ({reasons})",
            locate(shown, ("design_space",)),
            "allow at least one spring, brake or motor, e.g. motors: all"
            + (", or widen design_space.envelope" if left_b or left_m else ""),
        )
    return ResolvedParts(
        springs=springs,
        brakes=brakes,
        motors=motors,
        transmissions=tuple(catalog.transmission(i) for i in ids["transmissions"]),
        brake_transmissions=tuple(catalog.transmission(i) for i in ids["brake_transmissions"]),
        envelope_excluded=tuple(left_b + left_m),
    )
