import json

import numpy as np
import pytest

from simgen.humanoid.looks import look as L
from simgen.humanoid.looks import look_from_dict, look_to_dict, sample_look


def _signature(look) -> tuple:
    """What makes two looks visibly different: the discrete choices and coarse colour bins (4 per channel) of
    skin, hair, top, outer, bottom and shoes."""

    def q(rgb) -> tuple[int, ...]:
        return tuple(int(min(c * 4, 3.999)) for c in rgb)

    top, out = look.top, look.outer
    return ((top.kind, top.fabric.pattern, top.print, top.neckline, round(top.sleeve * 3)),
            (out.kind, out.open_front) if out else None, (look.bottom.kind, look.bottom.fabric.weave),
            look.shoes.kind, look.hair.style, look.headwear.kind, look.bag.kind, look.glasses, look.face.beard,
            q(look.skin.rgb), q(look.hair.rgb), q(top.fabric.rgb), q(out.fabric.rgb) if out else None,
            q(look.bottom.fabric.rgb), q(look.shoes.rgb))


def test_sampling_is_deterministic_and_seeds_differ():
    assert sample_look(11) == sample_look(11)
    assert sample_look(11, age_years=70, femininity=0.9) == sample_look(11, age_years=70, femininity=0.9)
    assert sample_look(11) != sample_look(12)


def test_500_seeds_give_500_visibly_different_looks():
    looks = [sample_look(s) for s in range(500)]
    full = {_signature(x) for x in looks}
    assert len(full) == 500  # every look differs in a discrete choice or a coarse colour bin
    # Without any colour: the discrete outfit (garment kinds, patterns, styles, accessories) alone.
    outfits = {s[:9] for s in full}
    assert len(outfits) >= 450, len(outfits)
    # And the clothes' colours alone (top, outer, bottom, shoes bins) spread widely too.
    assert len({s[11:] for s in full}) >= 350  # 391 at the time of writing


@pytest.mark.slow
def test_options_are_all_used_and_valid():
    looks = [sample_look(s) for s in range(1500)]
    for field, allowed in (("top.kind", L.TOP_KINDS), ("bottom.kind", L.BOTTOM_KINDS), ("shoes.kind", L.SHOE_KINDS),
                           ("hair.style", L.HAIR_STYLES), ("headwear.kind", L.HEADWEAR), ("bag.kind", L.BAGS),
                           ("glasses", L.GLASSES), ("face.beard", L.BEARDS), ("socks.length", L.SOCK_LENGTHS)):
        def get(x, f=field):
            for part in f.split("."):
                x = getattr(x, part)
            return x
        used = {get(x) for x in looks}
        assert used <= set(allowed), field
        missing = set(allowed) - used - {"none"} - ({"blouse", "jacket", "blazer", "coat", "puffer"} if field ==
                                                    "top.kind" else set())
        assert not missing, (field, missing)
    outers = {x.outer.kind for x in looks if x.outer}
    assert {"jacket", "blazer", "coat", "puffer", "hoodie"} <= outers
    patterns = {x.top.fabric.pattern for x in looks} | {x.bottom.fabric.pattern for x in looks}
    assert set(L.FABRIC_PATTERNS) <= patterns
    prints = {x.top.print for x in looks}
    assert set(L.PRINTS) <= prints


@pytest.mark.slow
def test_skin_spans_the_human_range_and_hair_follows_it():
    looks = [sample_look(s) for s in range(800)]
    lum = np.array([np.dot(x.skin.rgb, [0.3, 0.59, 0.11]) for x in looks])
    assert lum.min() < 0.25 and lum.max() > 0.8
    dark = [x for x, v in zip(looks, lum, strict=True) if v < 0.35]
    light = [x for x, v in zip(looks, lum, strict=True) if v > 0.7]
    assert len(dark) > 80 and len(light) > 80
    def is_blond(x):
        return np.mean(x.hair.rgb) > 0.45 and x.hair.rgb[2] < 0.6 * x.hair.rgb[0] + 0.05

    assert sum(map(is_blond, light)) > 5 * max(sum(map(is_blond, dark)), 1)


def test_age_shapes_the_outfit():
    kids = [sample_look(s, age_years=8, femininity=0.5) for s in range(300)]
    old = [sample_look(s, age_years=78, femininity=0.5) for s in range(300)]
    assert all(x.age_group == "child" for x in kids) and all(x.age_group == "elderly" for x in old)
    assert not any(x.face.beard != "none" for x in kids)
    assert not any(x.outer and x.outer.kind == "blazer" for x in kids)
    grey = sum(np.std(x.hair.rgb) < 0.03 and np.mean(x.hair.rgb) > 0.4 for x in old)
    assert grey > 150
    assert sum(x.bag.kind == "backpack" for x in kids) > sum(x.bag.kind == "backpack" for x in old)


def test_json_round_trip_and_bad_keys():
    for s in range(40):
        look = sample_look(s)
        assert look_from_dict(json.loads(json.dumps(look_to_dict(look)))) == look
    d = look_to_dict(sample_look(1))
    d["top"]["sleeves"] = 1
    with pytest.raises(ValueError, match=r"look\.top: unknown key 'sleeves'"):
        look_from_dict(d)
