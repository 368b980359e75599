"""Authenticated datagrams of `railride.realtime.link`: the shared key and the tag that
every datagram carries when the link has one (HMAC-SHA256 of the whole datagram, truncated).
"""

from __future__ import annotations

import hashlib
import hmac
from pathlib import Path

from railride.errors import InputError
from railride.realtime.protocol import Datagram

TAG_SIZE = 16  # bytes: HMAC-SHA256 truncated to 128 bits (as RFC 4868's HMAC-SHA-256-128)
KEY_MIN = 16  # bytes a key file must hold


def read_key(path: str | Path) -> bytes:
    """The shared key in a key file.

    Parameters
    ----------
    path : str or Path
        The key file, e.g. the output of ``head -c 32 /dev/urandom | base64``.

    Returns
    -------
    bytes
        Its bytes, surrounding whitespace removed.

    Raises
    ------
    InputError
        The file cannot be read, or holds fewer than `KEY_MIN` bytes.
    """
    try:
        key = Path(path).read_bytes().strip()
    except OSError as exc:
        raise InputError(
            f"cannot read the key file: {exc.strerror}", source=str(path), key="--key"
        ) from None
    if len(key) < KEY_MIN:
        raise InputError(
            f"the key file holds {len(key)} bytes, at least {KEY_MIN} expected",
            source=str(path),
            key="--key",
        )
    return key


class Signer:
    """Appends and checks the tag of each datagram: HMAC-SHA256 over the whole datagram
    (header and payload) with the shared key, truncated to `TAG_SIZE` bytes.

    Parameters
    ----------
    key : bytes
        The shared key (`read_key`).
    """

    def __init__(self, key: bytes):
        self._mac = hmac.new(key, digestmod=hashlib.sha256)

    def tag(self, data: Datagram) -> bytes:
        """The tag of a datagram.

        Parameters
        ----------
        data : bytes, bytearray or memoryview
            The datagram.

        Returns
        -------
        bytes
            Its `TAG_SIZE`-byte tag.
        """
        mac = self._mac.copy()
        mac.update(data)
        return mac.digest()[:TAG_SIZE]

    def sign(self, data: Datagram) -> bytes:
        """A datagram with its tag appended.

        Parameters
        ----------
        data : bytes, bytearray or memoryview
            The datagram.

        Returns
        -------
        bytes
            ``data`` and its tag.
        """
        return bytes(data) + self.tag(data)

    def verify(self, data: Datagram) -> memoryview | None:
        """The datagram without its tag if the tag is right, else None.

        Parameters
        ----------
        data : bytes, bytearray or memoryview
            A datagram as received, tag last.

        Returns
        -------
        memoryview or None
            A view of ``data`` without the tag; None for a wrong tag or a datagram no
            longer than one.
        """
        if len(data) <= TAG_SIZE:
            return None
        body = memoryview(data)[:-TAG_SIZE]
        return body if hmac.compare_digest(self.tag(body), data[-TAG_SIZE:]) else None
