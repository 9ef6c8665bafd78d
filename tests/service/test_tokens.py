"""Tokens from the CLI: create, list (never the token), revoke by id or by the token; a revoked token stops."""

import pytest

from retailmap.cli import main
from retailmap.memory.db import open_db
from retailmap.service import tokens


def _create(db, capsys, *args):
    assert main(["token", "create", "--db", str(db), *args]) == 0
    return capsys.readouterr().out.strip()


def test_revoke_by_token_and_by_id(tmp_path, capsys):
    """Revoked tokens no longer look up; the other keeps working; list shows who was revoked, no secrets."""
    db = tmp_path / "store.db"
    robot = _create(db, capsys, "--store", "model", "--role", "robot", "--label", "robot 1")
    viewer = _create(db, capsys, "--store", "model", "--role", "viewer")
    admin = _create(db, capsys, "--role", "admin")
    conn = open_db(db)
    assert all(tokens.lookup(conn, t) is not None for t in (robot, viewer, admin))

    assert main(["token", "revoke", "--db", str(db), "--token", robot]) == 0
    assert "token 1 (robot, model) revoked at" in capsys.readouterr().out
    assert tokens.lookup(conn, robot) is None and tokens.lookup(conn, viewer) is not None

    assert main(["token", "revoke", "--db", str(db), "--id", "3"]) == 0
    assert "token 3 (admin, every store) revoked" in capsys.readouterr().out
    assert tokens.lookup(conn, admin) is None and tokens.lookup(conn, viewer) is not None

    first = tokens.list_tokens(conn)[0].revoked_at
    assert main(["token", "revoke", "--db", str(db), "--id", "1"]) == 0  # again: the first time is kept
    capsys.readouterr()
    assert tokens.list_tokens(conn)[0].revoked_at == first

    assert main(["token", "list", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    lines = out.strip().splitlines()
    assert lines[0].split("\t") == ["id", "store", "role", "label", "created", "revoked"] and len(lines) == 4
    rows = [line.split("\t") for line in lines[1:]]
    expected = [["1", "model", "robot", "robot 1"], ["2", "model", "viewer", ""], ["3", "*", "admin", ""]]
    assert [r[:4] for r in rows] == expected
    assert rows[0][5] and not rows[1][5] and rows[2][5]
    assert not any(t in out for t in (robot, viewer, admin))
    conn.close()


@pytest.mark.parametrize(
    "args,message",
    [(["--id", "9"], "no token with id 9"), (["--token", "rm_unknown"], "no token like the one given")],
)
def test_unknown_tokens_are_one_line_errors(tmp_path, capsys, args, message):
    """An unknown id or token exits 2 with one line; a missing database is refused, never created."""
    db = tmp_path / "store.db"
    _create(db, capsys, "--role", "admin")
    assert main(["token", "revoke", "--db", str(db), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err
    missing = tmp_path / "none.db"
    assert main(["token", "revoke", "--db", str(missing), "--id", "1"]) == 2
    assert main(["token", "list", "--db", str(missing)]) == 2
    assert "no such database" in capsys.readouterr().err and not missing.exists()
