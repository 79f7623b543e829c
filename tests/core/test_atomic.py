"""The atomic writer: a failed write leaves nothing behind."""

import pytest

from scallop.core.atomic import atomic_path


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.parquet"
    target.write_text("earlier result")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash mid-write")
    assert target.read_text() == "earlier result"
    assert list(tmp_path.iterdir()) == [target]
