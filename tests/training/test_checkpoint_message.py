"""A checkpoint that cannot be read gets synthgen's own one-line message, never torch's advice."""

from __future__ import annotations

import pytest

from synthgen.cli import main
from synthgen.testing import write_fake_dataset


@pytest.mark.parametrize("content", [b"not a checkpoint", b"PK\x03\x04 a torn zip"])
def test_garbage_checkpoint_message_is_synthgens_own(tmp_path, capsys, content):
    pytest.importorskip("torch")
    junk = tmp_path / "junk.pt"
    junk.write_bytes(content)
    data = write_fake_dataset(tmp_path / "ds", sequences=1, frames=2)
    code = main(["evaluate", "--checkpoint", str(junk), "--data", str(data), "--out", str(tmp_path / "m.json")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "not a readable checkpoint" in err[0]
    assert "weights_only" not in err[0] and "will likely succeed" not in err[0]
