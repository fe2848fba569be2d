"""The README's Python example, executed as written."""

import re

import numpy as np


def test_readme_python_example(ars_module, source_dir):
    readme = (source_dir / "README.md").read_text()
    section = readme[readme.index("\n## Python\n"):]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    scope = {}
    exec(compile(block, "README.md (## Python)", "exec"), scope)
    assert scope["B"].shape == (11, 11)
    assert np.all(np.linalg.eigvalsh(scope["B"]) > 0)
    assert scope["log"].shape[0] == scope["summary"]["timing"]["steps"]
    assert scope["summary"]["outcome"]["diverged"] is False
