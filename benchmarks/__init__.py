"""Benchmarks of the project (scripts, never timed tests): ``python -m benchmarks``."""

from pathlib import Path

#: The results page every benchmark writes its table into.
README = Path(__file__).with_name("README.md")


def write_results(text: str, begin: str, end: str, heading: str) -> None:
    """Put ``text`` (starting with ``begin``, ending with ``end``) in place of the block
    between those markers in benchmarks/README.md, or append it under ``heading``."""
    readme = README.read_text()
    if begin in readme:
        head, rest = readme.split(begin, 1)
        readme = head + text + rest.split(end, 1)[1]
    else:
        readme = readme.rstrip() + f"\n\n## {heading}\n\n" + text + "\n"
    README.write_text(readme)
