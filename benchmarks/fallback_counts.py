"""The toolkit's fallbacks of the method in a benchmark's rows, counted by kind
(:class:`cortical.fallbacks.Fallback`), the plans whose routes cross grown elements apart
(grown elements are map elements for the scene, not a fallback). Shared by
``bench_mbm.py`` and ``bench_navigation.py``."""

from __future__ import annotations


def fallbacks_of(result) -> list[str]:
    """The fallbacks of the method a plan used (``result.fallbacks``, else the summary's
    ``fallbacks``), as the summary names them (:class:`cortical.fallbacks.Fallback` values,
    sorted), else []."""
    named = getattr(result, "fallbacks", None)
    if named is None:
        named = result.summary.get("fallbacks") if hasattr(result.summary, "get") else None
    return sorted(str(getattr(f, "value", f)) for f in (named or ()))


def route_sources_of(result) -> dict:
    """The inner nodes of a plan's routes by source, summed over its targets: {map, grown,
    bridge} (the grown elements are map elements for this scene, not a fallback: counted
    apart)."""
    out = {"map": 0, "grown": 0, "bridge": 0}
    for nav in result.summary.get("navigation") or ():
        for k, v in (nav.get("route") or {}).items():
            out[k] = out.get(k, 0) + int(v)
    return out


def count_fallbacks(rows: list[dict]) -> dict:
    """{fallback name: plans that used it} over the toolkit's rows (names in sorted order),
    and ``grown``: the plans whose route crosses grown elements."""
    out: dict = {}
    for r in rows:
        for name in r.get("fallbacks") or ():
            out[name] = out.get(name, 0) + 1
    counts = dict(sorted(out.items()))
    counts["grown"] = sum(bool((r.get("route") or {}).get("grown")) for r in rows)
    return counts


def fallback_cell(counts: dict) -> str:
    """The table's cell: ``bridge 2, route followed 1; grown 3`` (``-`` for none)."""
    kinds = ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in counts.items() if k != "grown")
    grown = f"grown {counts['grown']}" if counts.get("grown") else ""
    return "; ".join(x for x in (kinds, grown) if x) or "-"
