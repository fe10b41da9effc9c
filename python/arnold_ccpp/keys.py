"""Secret keys: where every random choice of a keyed plan comes from.

A key is 32 (or more) secret bytes. Every random draw of a keyed planner comes from a stream
derived from the key and a *purpose* label (for example ``"greedy/starts"``) and an index (for
example the pass of a patrol), never from global random state, so the same key and inputs give the
same plan bit for bit on any machine and thread count, and streams of different purposes are
independent.

The stream is BLAKE2b in keyed mode used as a pseudo-random function in counter mode: block ``i``
of the stream for ``(key, purpose, index)`` is ``BLAKE2b(key=H(key), person="arnold-ccpp",
data=purpose ‖ index ‖ i)``. BLAKE2b is a keyed PRF (RFC 7693), so without the key the stream is
indistinguishable from uniform bytes; the key is first hashed to BLAKE2b's 64-byte key size, so
keys of any length are accepted.

A key is never printed, logged or written: reports carry :func:`fingerprint` only.
"""

from __future__ import annotations

import hashlib
import os
import secrets
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError

#: Bytes of a new key (256 bits).
KEY_BYTES = 32
#: Fewest bytes accepted in a bytes key (128 bits); ints and strings are hashed and always accepted.
MIN_KEY_BYTES = 16
#: The environment variable the command line reads a key from when no ``--key-file`` is given.
KEY_ENV = "ARNOLD_CCPP_KEY"
_PERSON = b"arnold-ccpp"


class Key:
    """A normalised secret key (bytes) whose ``repr`` and ``str`` show the fingerprint only, so
    printing a planner's arguments or a traceback never reveals the key."""

    __slots__ = ("_bytes",)

    def __init__(self, raw: bytes) -> None:
        self._bytes = bytes(raw)

    def __bytes__(self) -> bytes:
        return self._bytes

    def __repr__(self) -> str:
        return f"Key(fingerprint={fingerprint(self)!r})"

    __str__ = __repr__

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Key) and secrets.compare_digest(self._bytes, other._bytes)

    def __hash__(self) -> int:
        return hash(("arnold-ccpp-key", hashlib.blake2b(self._bytes, digest_size=8).digest()))

    def __reduce__(self) -> tuple[Any, ...]:
        # Keys cross process boundaries (studies on executors) as bytes.
        return (Key, (self._bytes,))


def new_key() -> bytes:
    """32 random bytes from the operating system's generator (:mod:`secrets`)."""
    return secrets.token_bytes(KEY_BYTES)


def as_key(key: Any, name: str = "key") -> Key:
    """``key`` normalised: bytes (at least 16), a non-negative int (its minimal big-endian bytes,
    for reproducible studies with small integer keys) or a non-empty str (UTF-8), or a
    :class:`Key`. Raises ``ParameterError`` (naming ``name``, never echoing the value) or
    ``TypeError``."""
    if isinstance(key, Key):
        return key
    if isinstance(key, bool):
        raise TypeError(f"{name} must be bytes, an int or a str, got bool")
    if isinstance(key, bytes | bytearray | memoryview):
        raw = bytes(key)
        if len(raw) < MIN_KEY_BYTES:
            raise ParameterError(
                f"invalid {name}: {len(raw)} bytes; expected at least {MIN_KEY_BYTES} bytes "
                f"(ac.new_key() makes {KEY_BYTES})"
            )
        return Key(b"b" + raw)
    if isinstance(key, int | np.integer):
        k = int(key)
        if k < 0:
            raise ParameterError(f"invalid {name}: a negative int; expected an int >= 0")
        return Key(b"i" + k.to_bytes(max(1, (k.bit_length() + 7) // 8), "big"))
    if isinstance(key, str):
        if not key:
            raise ParameterError(f"invalid {name}: an empty string; expected a non-empty str")
        return Key(b"s" + key.encode("utf-8"))
    raise TypeError(f"{name} must be bytes, an int or a str, got {type(key).__name__}")


def fingerprint(key: Any) -> str:
    """A public 16-hex-digit fingerprint of ``key`` (BLAKE2b with its own label): tells keys
    apart in reports without revealing them."""
    raw = bytes(as_key(key))
    return hashlib.blake2b(raw, digest_size=8, person=b"arnold-ccpp-fp").hexdigest()


def _block(key: Key, purpose: str, index: int, counter: int) -> bytes:
    h = hashlib.blake2b(digest_size=64, key=hashlib.blake2b(bytes(key)).digest(), person=_PERSON)
    label = purpose.encode("utf-8")
    h.update(len(label).to_bytes(4, "big") + label)
    h.update(index.to_bytes(8, "big") + counter.to_bytes(8, "big"))
    return h.digest()


def stream(key: Any, purpose: str, index: int = 0, n_bytes: int = 64) -> bytes:
    """``n_bytes`` bytes of the keyed stream for ``(purpose, index)``."""
    k = as_key(key)
    if not isinstance(purpose, str) or not purpose:
        raise ParameterError(f"invalid purpose = {purpose!r}: expected a non-empty str")
    if isinstance(index, bool) or not isinstance(index, int | np.integer) or index < 0:
        raise ParameterError(f"invalid index = {index!r}: expected an int >= 0")
    blocks = (n_bytes + 63) // 64
    return b"".join(_block(k, purpose, int(index), i) for i in range(blocks))[:n_bytes]


def uniform(key: Any, purpose: str, size: int, index: int = 0) -> np.ndarray:
    """``size`` float64 numbers uniform in [0, 1) from the keyed stream (53 random bits each)."""
    words = np.frombuffer(stream(key, purpose, index, 8 * size), dtype=">u8").astype(np.uint64)
    return (words >> np.uint64(11)).astype(np.float64) * (1.0 / (1 << 53))


def seed_words(key: Any, purpose: str, index: int = 0, n: int = 8) -> list[int]:
    """``n`` 32-bit words of the keyed stream: a seed for a generator that needs one (for example
    ``numpy.random.SeedSequence``) in a baseline whose own law is not the secret."""
    return [int(w) for w in np.frombuffer(stream(key, purpose, index, 4 * n), dtype=">u4")]


def read_key(path: str | os.PathLike[str] | None = None, env: str = KEY_ENV) -> Key | None:
    """The key in file ``path`` (its bytes, surrounding whitespace stripped when it is text of
    hex digits), else in the environment variable ``env`` (hex, or any text), else None. The
    value is never echoed in an error."""
    if path is not None:
        p = Path(path)
        try:
            raw = p.read_bytes()
        except OSError as e:
            raise ParameterError(f"invalid key file {str(path)!r}: {e.strerror}") from None
        return _decode(raw, f"key file {str(path)!r}")
    text = os.environ.get(env)
    if text is None or text == "":
        return None
    return _decode(text.encode("utf-8"), f"environment variable {env}")


def _decode(raw: bytes, where: str) -> Key:
    text = raw.strip()
    try:
        decoded = bytes.fromhex(text.decode("ascii"))
        if len(decoded) >= MIN_KEY_BYTES:
            return as_key(decoded, where)
    except (UnicodeDecodeError, ValueError):
        pass
    if len(raw) < MIN_KEY_BYTES:
        raise ParameterError(
            f"invalid {where}: {len(raw)} bytes; expected at least {MIN_KEY_BYTES} bytes "
            "(arnold-ccpp key new writes one)"
        )
    return as_key(raw, where)


def derive(key: Any, purpose: str, index: int = 0) -> Key:
    """A new key for ``(purpose, index)`` drawn from ``key``'s stream: fresh, independent keyed
    randomness for one stretch of work (for example pass ``index`` of a patrol) that any planner
    taking a key can use as its own."""
    return Key(b"d" + stream(key, purpose, index, KEY_BYTES))


def jittered_grid(
    key: Any, purpose: str, lo: float, hi: float, spacing: float, index: int = 0
) -> np.ndarray:
    """The square grid ``lo..hi`` with ``spacing`` (x outer, y inner, as
    :func:`~arnold_ccpp.candidates.start_grid`), every point moved by a keyed offset uniform in
    ``[-spacing/2, spacing/2)`` on each axis and clipped to ``[lo, hi]``: float64 ``(m * m, 2)``.
    Each point stays in its own grid cell, so the grid keeps its density while no point can be
    guessed without the key."""
    per_axis = int(np.floor((hi - lo) / spacing + 1e-9)) + 1
    axis = lo + spacing * np.arange(per_axis, dtype=np.float64)
    xs, ys = np.meshgrid(axis, axis, indexing="ij")
    u = uniform(key, purpose, 2 * per_axis * per_axis, index).reshape(-1, 2)
    pts = np.column_stack([xs.ravel(), ys.ravel()]) + (u - 0.5) * spacing
    return np.clip(pts, lo, hi)
