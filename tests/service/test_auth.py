"""Access tokens and roles: random tokens stored as digests, what each role may do."""

from retailmap.service.auth import Principal, Role, new_token, token_digest


def test_tokens_are_random_and_stored_as_digests():
    """Two tokens differ; the digest is SHA-256 hex and does not contain the token."""
    a, b = new_token(), new_token()
    assert a != b and a.startswith("rm_") and len(a) > 40
    d = token_digest(a)
    assert len(d) == 64 and a not in d


def test_roles():
    """Robots upload only to their store, viewers only read theirs, admins do everything."""
    robot, viewer, admin = (
        Principal(1, "s1", Role.ROBOT),
        Principal(2, "s1", Role.VIEWER),
        Principal(3, None, Role.ADMIN),
    )
    assert robot.may_upload("s1") and not robot.may_upload("s2") and robot.may_read("s1")
    assert not viewer.may_upload("s1") and viewer.may_read("s1") and not viewer.may_read("s2")
    assert admin.may_upload("s2") and admin.may_read("s2")
