"""Secret keys: normalisation, the keyed stream, derived keys, the keyed start grid, key files."""

import hashlib

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import keys

KEY = bytes(range(32))


def flip(raw, bit=0):
    b = bytearray(raw)
    b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


def test_new_key_is_32_random_bytes():
    a, b = keys.new_key(), keys.new_key()
    assert isinstance(a, bytes) and len(a) == 32 and a != b


def test_stream_is_blake2b_in_counter_mode():
    # An independent reference of the documented construction.
    k = keys.as_key(KEY)
    h = hashlib.blake2b(
        digest_size=64, key=hashlib.blake2b(bytes(k)).digest(), person=b"arnold-ccpp"
    )
    h.update((4).to_bytes(4, "big") + b"test" + (3).to_bytes(8, "big") + (1).to_bytes(8, "big"))
    assert keys.stream(KEY, "test", 3, 128)[64:] == h.digest()


def test_same_key_same_bits_and_one_flipped_bit_changes_everything():
    a = keys.uniform(KEY, "p", 1000)
    assert np.array_equal(a, keys.uniform(KEY, "p", 1000))
    b = keys.uniform(flip(KEY, 77), "p", 1000)
    assert not np.any(a == b)
    assert not np.any(a == keys.uniform(KEY, "q", 1000))  # purposes are independent
    assert not np.any(a == keys.uniform(KEY, "p", 1000, index=1))


def test_key_forms_are_distinct_and_repr_hides_the_key():
    assert keys.as_key(5) != keys.as_key("5") != keys.as_key(b"5" * 16)
    k = keys.as_key(KEY)
    assert KEY.hex() not in repr(k) and keys.fingerprint(KEY) in repr(k)
    with pytest.raises(ac.ParameterError, match="at least 16 bytes"):
        keys.as_key(b"short")
    with pytest.raises(TypeError, match="got float"):
        keys.as_key(1.5)


def test_derived_keys_are_fresh_and_reproducible():
    d0, d1 = keys.derive(KEY, "patrol/pass", 0), keys.derive(KEY, "patrol/pass", 1)
    assert d0 == keys.derive(KEY, "patrol/pass", 0) and d0 != d1
    assert keys.fingerprint(d0) != keys.fingerprint(KEY)
    assert not np.any(keys.uniform(d0, "x", 100) == keys.uniform(d1, "x", 100))


def test_jittered_grid_keeps_every_point_in_its_own_cell():
    g = keys.jittered_grid(KEY, "candidates/starts", 0.0, 10.0, 0.1)
    plain = ac.start_grid(0.0, 10.0, 0.1)
    assert g.shape == plain.shape
    assert np.all(np.abs(g - plain) <= 0.05 + 1e-12)
    assert np.all((g >= 0) & (g <= 10))
    # The offsets look uniform on [-0.05, 0.05): mean near 0, spread near 0.1 / sqrt(12).
    off = (g - plain)[(plain > 0.05).all(axis=1) & (plain < 9.95).all(axis=1)]
    assert abs(off.mean()) < 2e-3 and abs(off.std() - 0.1 / np.sqrt(12)) < 2e-3
    assert not np.array_equal(g, keys.jittered_grid(flip(KEY), "candidates/starts", 0, 10, 0.1))


def test_read_key_from_file_and_environment_without_echoing_it(tmp_path, monkeypatch):
    f = tmp_path / "key"
    f.write_text(KEY.hex() + "\n")
    assert keys.read_key(f) == keys.as_key(KEY)
    monkeypatch.setenv(keys.KEY_ENV, KEY.hex())
    assert keys.read_key(None) == keys.as_key(KEY)
    short = tmp_path / "short"
    short.write_bytes(b"abc")
    with pytest.raises(ac.ParameterError) as e:
        keys.read_key(short)
    assert "abc" not in str(e.value)
