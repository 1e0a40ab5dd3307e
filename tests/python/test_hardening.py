"""Issue 34's classes from Python: the command line's rules for writing
files, one engine shared by threads, one run's stop, and the argument and
configuration checks the command line makes."""
import pytest

import dragdem


def test_save_checkpoint_replaces_a_file_only_with_force(tiny_toml, tmp_path):
    e = dragdem.Engine.from_config(dragdem.load_config(tiny_toml))
    target = tmp_path / "mine.txt"
    target.write_text("a user's file\n")
    with pytest.raises(dragdem.Error, match="exists: refusing to replace it.*force=True"):
        e.save_checkpoint(str(target))
    assert target.read_text() == "a user's file\n"
    e.save_checkpoint(str(target), force=True)
    assert dragdem.read_checkpoint(str(target))["meta"]["kind"] == "engine"
