"""Cell selections of a scenario: ``"all"``, a cell kind, a list of cell ids or a
pattern table, turned into one weight per cell (by cell id)."""

from missions.scenario.errors import ScenarioError
from structure.patterns import PatternError
from structure.patterns import pattern_weights as weights_of


def pattern_weights(pattern, shape, file="<pattern>", parts=()):
    """Per-cell weights (list of floats, by cell id) of a validated pattern table.

    The weights are :func:`structure.patterns.pattern_weights`; a parameter it
    rejects becomes a :class:`ScenarioError` at ``parts + (parameter,)``.
    """
    params = {k: pattern.get(k) for k in ("center", "width", "radius", "index", "weights")}
    if pattern["kind"] == "line":
        params["line_width"], params["width"] = pattern["width"], None
        params["axis"] = pattern["axis"]
    if pattern["kind"] == "checkerboard":
        params["parity"] = pattern["parity"]
    try:
        w = weights_of(pattern["kind"], shape, layer=pattern["layer"], scale=pattern["scale"],
                       **{k: v for k, v in params.items() if v is not None})
    except PatternError as error:
        raise ScenarioError(file, parts + (error.parameter,), str(error)) from None
    return w.tolist()


def selection_weights(cells, shape, cell_kinds, file, parts):
    count = shape[0] * shape[1] * shape[2]
    if cells == "all":
        return [1.0] * count
    if isinstance(cells, str):
        return [1.0 if kind == cells else 0.0 for kind in cell_kinds]
    if isinstance(cells, tuple):
        weights = [0.0] * count
        for index, cell in enumerate(cells):
            if cell >= count:
                raise ScenarioError(file, parts + (index,), f"expected a cell id 0..{count - 1}; "
                                    f"found {cell}")
            weights[cell] = 1.0
        return weights
    return pattern_weights(cells, shape, file, parts)
