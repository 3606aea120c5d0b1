"""The demo's, the video's and the blind controls' commands refuse a bad flag in argparse's one line, first."""

from __future__ import annotations

import pytest

from auvbench import blind, demo, video


@pytest.mark.parametrize(
    ("main", "argv", "message"),
    [
        (demo.main, ["--scenario", "auvbench/Nope-v0"], "argument --scenario: unknown scenario 'auvbench/Nope-v0'"),
        (demo.main, ["--scenario", "Pendulum-v1"], "argument --scenario: unknown scenario 'Pendulum-v1'"),
        (demo.main, ["--out", "/nonexistent/folder/x.png"], "--out: folder /nonexistent/folder does not exist"),
        (demo.main, ["--out", "/tmp/picture"], "--out: /tmp/picture must be a .png file"),
        (blind.main, ["--scenario", "auvbench/Nope-v1"], "argument --scenario: unknown scenario 'auvbench/Nope-v1'"),
        (video.main, ["--scenario", "auvbench/Nope-v0"], "argument --scenario: unknown scenario 'auvbench/Nope-v0'"),
        (video.main, ["--out", "/tmp/clip.png"], "--out: /tmp/clip.png must be a .gif file"),
    ],
)
def test_a_bad_flag_is_a_usage_error(main, argv, message, capsys):
    """These were tracebacks (NameNotFound, AttributeError, KeyError), the missing folder after the episode ran."""
    with pytest.raises(SystemExit) as exited:
        main(argv)
    assert exited.value.code == 2
    err = capsys.readouterr().err.splitlines()[-1]
    assert message in err, err
