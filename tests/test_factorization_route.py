"""Every sparse solve goes through structure/solvers/factorization.py (issue 22 §2), and the
mass solves routed there agree with SciPy's ``spsolve`` (SuperLU with its default
ordering, another code path) to round-off.

The route is checked on the source: a static scan (``ast``) of ``structure``, ``orbit`` and
``missions`` for names of ``scipy.sparse.linalg`` (and of other sparse direct solvers)
used outside the factorisation module and its backends.
"""

import ast
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from helpers import cell_structure

from structure.solvers import factorization
from structure.solvers.factorization import NewtonFactorization, solve_positive_definite

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("structure", "orbit", "missions")
#: The factorisation module and its backends: the only modules that solve with SciPy's
#: sparse solvers, MKL PARDISO or another sparse direct solver.
BACKENDS = {"structure/solvers/factorization.py", "structure/solvers/pardiso.py",
            "structure/solvers/factor_interface.py"}
#: What may be used of ``scipy.sparse.linalg`` elsewhere: Lanczos (given its factorised
#: shift-invert operator, see below) and operators; no solver, no factorisation.
ALLOWED = {"eigsh", "LinearOperator", "aslinearoperator", "norm"}
#: Packages of sparse direct solvers (used through the backends only).
SOLVER_PACKAGES = ("pypardiso", "sksparse", "scikits.umfpack", "pymumps", "mumps", "petsc4py")


def _imported_names(tree: ast.AST) -> dict[str, str]:
    """Local names bound by the imports of ``tree`` and the dotted names they stand for."""
    names: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                root = alias.name.split(".")[0]
                names[alias.asname or root] = alias.name if alias.asname else root
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for alias in node.names:
                names[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    return names


def _dotted(node: ast.expr, names: dict[str, str]) -> str | None:
    """The dotted name an attribute chain ``a.b.c`` stands for (its root resolved by the imports)."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name) or node.id not in names:
        return None
    return ".".join([names[node.id], *reversed(parts)])


def violations(source: str) -> list[str]:
    """What ``source`` uses of the sparse solvers outside the factorisation module: names of
    ``scipy.sparse.linalg`` outside :data:`ALLOWED`, imports of :data:`SOLVER_PACKAGES`,
    and ``eigsh(..., sigma=...)`` without the ``OPinv`` it would otherwise factorise."""
    tree = ast.parse(source)
    names = _imported_names(tree)
    found = [f"imports {full}" for full in names.values()
             if any(full == p or full.startswith(p + ".") for p in SOLVER_PACKAGES)]
    prefix = "scipy.sparse.linalg."
    for node in ast.walk(tree):
        full = _dotted(node, names) if isinstance(node, (ast.Attribute, ast.Name)) else None
        if full and full.startswith(prefix) and full[len(prefix):].split(".")[0] not in ALLOWED:
            found.append(f"line {node.lineno}: {full}")
        if isinstance(node, ast.Call) and _dotted(node.func, names) == prefix + "eigsh":
            keywords = {k.arg for k in node.keywords}
            if "sigma" in keywords and "OPinv" not in keywords:
                found.append(f"line {node.lineno}: eigsh with sigma, without OPinv")
    return sorted(set(found))


def test_no_sparse_solve_outside_the_factorisation_module():
    files = [p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))]
    assert len(files) > 50                     # the scan sees the packages
    found = {str(p.relative_to(ROOT)): v for p in files
             if str(p.relative_to(ROOT)) not in BACKENDS and (v := violations(p.read_text()))}
    assert found == {}


@pytest.mark.parametrize("source", [
    "import scipy.sparse.linalg as spla\nx = spla.spsolve(A, b)",
    "from scipy.sparse.linalg import splu\nlu = splu(A)",
    "import scipy.sparse as sp\nx = sp.linalg.cg(A, b)",
    "from scipy.sparse import linalg\nf = linalg.factorized(A)",
    "import scipy\nx = scipy.sparse.linalg.spsolve(A, b)",
    "import pypardiso\nx = pypardiso.spsolve(A, b)",
    "import scipy.sparse.linalg as spla\nw, v = spla.eigsh(K, k=3, M=M, sigma=0.0)",
])
def test_the_scan_finds_a_direct_solve(source):
    assert violations(source)


def test_the_scan_lets_lanczos_with_its_operator_pass():
    assert violations("import scipy.sparse.linalg as spla\n"
                      "w, v = spla.eigsh(K, k=3, M=M, sigma=0.0, OPinv=op)\nn = spla.norm(K)") == []


def mass_problem(shape=(4, 3, 2), mass_model="corotational"):
    """A cell model's mass matrix, a right-hand side on its free DOF and the reference
    ``spsolve`` of its free block."""
    _, _, model = cell_structure(shape, mass_model=mass_model)
    M = model.mass_matrix(0.0, model.initial_state())
    free = model.free
    b = np.random.default_rng(22).standard_normal(free.size)
    return model, M, b, spla.spsolve(M[free][:, free].tocsc(), b)


@pytest.mark.parametrize("solver, precision", [("superlu", "double"), ("pardiso", "double"),
                                               ("pardiso", "single")])
def test_mass_solve_in_the_newton_factorisation_is_spsolve_to_round_off(solver, precision):
    # single: a 32-bit Cholesky, refined with double residuals to the double solution
    # (Higham 2002, §12.1: error contracting by κ(M) 2⁻²⁴ per step, κ(M) about 10³)
    if solver == "pardiso":
        pytest.importorskip("pypardiso")
    model, M, b, reference = mass_problem()
    f = NewtonFactorization(model.pattern, model.free, solver, precision)
    x = f.solve_positive_definite(M, b)
    assert np.abs(x - reference).max() < 1e-12 * np.abs(reference).max()


def test_lumped_mass_solve_is_a_division():
    model, M, b, reference = mass_problem(mass_model="lumped")
    x = solve_positive_definite(model.pattern, model.free, M, b)
    assert np.array_equal(x, b / M.diagonal()[model.free])
    assert np.abs(x - reference).max() <= 1e-15 * np.abs(reference).max()


def test_an_ill_conditioned_matrix_falls_back_to_a_double_factor(monkeypatch):
    # K + 1e-11 (K/M) M of a free cell model (K singular by its rigid modes): κ ≈ 3e12 ≫ 2²⁴,
    # so the single factor's refinement does not converge and the solve is redone with a
    # double factor, to the reference's accuracy κ 2⁻⁵³ ≈ 3e-4 (Higham 2002, §10.1)
    pytest.importorskip("pypardiso")
    model, M, b, _ = mass_problem()
    free = model.free
    K = model.evaluate(0.0, model.initial_state(), tangent=True).K
    A = (K + 1e-11 * K.diagonal()[free].mean() / M.diagonal()[free].mean() * M).tocsr()
    reference = np.linalg.solve(A[free][:, free].toarray(), b)
    redone = []
    double_solve = factorization.solve_positive_definite
    monkeypatch.setattr(factorization, "solve_positive_definite",
                        lambda *args: redone.append(1) or double_solve(*args))
    x = NewtonFactorization(model.pattern, free, "pardiso", "single").solve_positive_definite(A, b)
    assert redone == [1]
    assert np.abs(x - reference).max() < 1e-3 * np.abs(reference).max()
