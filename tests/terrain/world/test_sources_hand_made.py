"""The hand-made NIST-style fields shipped with the package."""


def test_the_hand_made_nist_fields_ship_with_the_package_and_load() -> None:
    from planlearn.terrain.world.sources import hand_made_sources

    sources = hand_made_sources()
    names = [s.field_id for s in sources]
    assert len(names) == 10 and names == sorted(names) and all(n.startswith("nist/") for n in names)
    for source in sources:
        field = source.load()
        assert (field.rows, field.cols) == (12, 12), source.field_id
        assert field.heights_m.min() >= 0.0 and field.heights_m.max() <= 0.30, source.field_id
    assert len({s.load().fingerprint() for s in sources}) == 10, "ten different fields"
