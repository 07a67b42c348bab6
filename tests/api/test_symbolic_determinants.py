"""Issue 17, part 4 over REST: the PRRRRP's symbolic Jacobian answers at once that its task has no determinant
(it timed out at 20 s), and the Puma's determinant says how it was obtained."""


def test_prrrrp_determinant_is_refused_with_the_reason(client):
    body = client.post("/v1/symbolic/jacobian", json={"robot": "prrrrp"}).json()
    assert body["complete"] and not body["timed_out"] and body["seconds"] < 15
    assert body["det"] is None and body["det_method"] == "refused" and "rank 5 < 6" in body["det_note"]
    assert body["J"] is not None


def test_puma_determinant_by_the_wrist_blocks(client):
    body = client.post("/v1/symbolic/jacobian", json={"robot": "puma560"}).json()
    assert body["complete"] and body["det_method"] == "wrist blocks" and "s5" in body["det"]
