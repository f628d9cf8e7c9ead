"""DDS isolation: every run takes a ROS domain of its own and discovers on localhost only.

Domain ids are handed out through lock files (``fcntl.flock``) in ``/tmp`` (:data:`LEASES`), so two
runs at once on one machine never share a domain; a lock dies with its process, so a crashed run
leaves nothing to clean.  The runner's child processes inherit the lock's file (``fileno``), so a
domain stays taken until the last process of its run has exited: a run started after a killed one
never lands in a domain where the killed run's nodes are still shutting down.  Ids 101-232 are
used (Fast DDS's port mapping allows up to 232; the low ids are left to the user's own graphs).
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from collections.abc import MutableMapping
from pathlib import Path

FIRST, LAST = 101, 232
LOOPBACK_PROFILE = Path(__file__).with_name("fastdds_loopback.xml")
"""Fast DDS participant profile: UDPv4 on the loopback interface, no shared memory, no multicast."""
USER_TRANSPORT_CHOICE = ("FASTDDS_BUILTIN_TRANSPORTS", "FASTRTPS_DEFAULT_PROFILES_FILE",
                         "FASTDDS_DEFAULT_PROFILES_FILE")
"""Environment variables by which a user chooses Fast DDS transports; the runner then keeps out."""


class DomainLease:
    def __init__(self, domain_id: int, handle: int):
        self.domain_id = domain_id
        self._handle = handle

    def fileno(self) -> int:
        """The locked file's descriptor (for ``subprocess.Popen(pass_fds=...)``)."""
        return self._handle

    def release(self) -> None:
        if self._handle >= 0:
            os.close(self._handle)
            self._handle = -1

    def apply(self, env: MutableMapping[str, str]) -> None:
        """Put a process environment (``os.environ``, or a child's copy) in this lease's domain,
        discovering on localhost only (``ROS_LOCALHOST_ONLY``, deprecated in Jazzy, is dropped).

        Unless ``env`` already chooses Fast DDS transports or a profile file, every process gets
        the project's profile (:data:`LOOPBACK_PROFILE`): UDPv4 on 127.0.0.1 only, no shared
        memory, no multicast.  ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is then ``SYSTEM_DEFAULT`` so that
        rmw_fastrtps leaves the profile's locators alone: its ``LOCALHOST`` setting opens Fast DDS's
        shared-memory transport whatever the transport settings say, and a killed process leaves
        that transport's segments and port locks in ``/dev/shm`` (a later run on the same ports
        was seen to miss its first samples).  A user's own transport choice keeps ``LOCALHOST``."""
        env["ROS_DOMAIN_ID"] = str(self.domain_id)
        env.pop("ROS_LOCALHOST_ONLY", None)
        if any(env.get(k) not in (None, "", str(LOOPBACK_PROFILE)) for k in USER_TRANSPORT_CHOICE):
            env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
            return
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT"
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(LOOPBACK_PROFILE)


LEASES = Path("/tmp") / "spacecraft_sim-domains"
"""Where the domain leases live: one folder for the whole machine, whatever ``TMPDIR`` a run has
(DDS domains are shared by every process on the machine, so must their leases be)."""


def _lease_folder() -> Path:
    try:
        if not LEASES.is_dir():
            LEASES.mkdir(exist_ok=True)
            os.chmod(LEASES, 0o1777)  # every user's runs lease here, as in /tmp itself
        return LEASES
    except OSError:  # no /tmp (or not writable): fall back to this user's temporary directory
        folder = Path(tempfile.gettempdir()) / "spacecraft_sim-domains"
        folder.mkdir(exist_ok=True)
        return folder


def _open_lock(path: Path) -> int:
    try:
        return os.open(path, os.O_CREAT | os.O_RDWR, 0o666)
    except PermissionError:  # another user's lease file: a read-only descriptor locks as well
        return os.open(path, os.O_RDONLY)


def acquire(preferred: int | None = None) -> DomainLease:
    folder = _lease_folder()
    candidates = [preferred] if preferred is not None else list(range(FIRST, LAST + 1))
    for d in candidates:
        fd = _open_lock(folder / f"{d}.lock")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        return DomainLease(d, fd)
    if preferred is not None:
        raise RuntimeError(
            f"ROS domain {preferred} is in use by another spacecraft_sim run (or by the nodes of one that is "
            "still shutting down); choose another --domain-id"
        )
    raise RuntimeError(f"no free ROS domain id in {FIRST}-{LAST}: too many runs at once")
