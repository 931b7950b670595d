"""Start and stop one patched PX4 SITL instance (SIH quadrotor, headless) from Python.

PX4 SITL uses fixed UDP ports on 127.0.0.1 (instance 0): it sends to 14550 (ground station)
and 14540 (offboard/API) and binds 18570 and 14580 for what comes back. So only one instance
runs at a time on a machine: :class:`Px4Sitl` takes an exclusive file lock for its lifetime.

    with Px4Sitl(workdir=Path("out/px4/run"), speed=4.0, params={"BF_PROFILE": 0}) as px4:
        px4.ports.offboard_url   # "udpin:127.0.0.1:14540" for pymavlink / the companion
        px4.ulog_files()         # PX4's own ULog(s) of this run, after stop()
"""

from __future__ import annotations

import fcntl
import math
import os
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from bambi_fw.px4.build import HOW_TO_GET, Px4BuildConfig, built_binary, sources_available

#: home of the SIH vehicle = the project's SITL home (the sample field), deg, deg, m AMSL
DEFAULT_HOME = (46.452895, 11.490920, 1445.0)
LOCK_PATH = Path(os.environ.get("BAMBI_PX4_LOCK", "/tmp/bambi_fw_px4_sitl.lock"))


class Px4SitlError(RuntimeError):
    """PX4 SITL could not be started or stopped; the message says why (and its console log)."""


@dataclass(frozen=True)
class Px4Ports:
    """PX4 SITL instance 0's MAVLink UDP ports on 127.0.0.1.

    PX4 sends to the *remote* ports; a client binds them (``udpin``) and PX4 learns the
    client's address from the first packet it gets back on its *local* port.
    """

    gcs_remote: int = 14550       #: ground-station link (normal mode): PX4 -> 127.0.0.1:14550
    gcs_local: int = 18570        #: PX4 binds this for the ground-station link
    offboard_remote: int = 14540  #: offboard/API link (onboard mode): PX4 -> 127.0.0.1:14540
    offboard_local: int = 14580   #: PX4 binds this for the offboard link

    @property
    def gcs_url(self) -> str:
        return f"udpin:127.0.0.1:{self.gcs_remote}"

    @property
    def offboard_url(self) -> str:
        return f"udpin:127.0.0.1:{self.offboard_remote}"

    @property
    def mavsdk_url(self) -> str:
        return f"udpin://0.0.0.0:{self.offboard_remote}"

    def as_dict(self) -> dict[str, Any]:
        return {"gcs_remote": self.gcs_remote, "gcs_local": self.gcs_local,
                "offboard_remote": self.offboard_remote, "offboard_local": self.offboard_local,
                "gcs_url": self.gcs_url, "offboard_url": self.offboard_url, "mavsdk_url": self.mavsdk_url}


@dataclass
class Px4Sitl:
    """One PX4 SITL process (SIH ``sihsim_quadx``) in ``workdir``.

    Attributes:
        workdir: PX4's working directory for this run (parameters, dataman, log/); created,
            and emptied first so every run starts from the firmware defaults.
        speed: PX4_SIM_SPEED_FACTOR (lockstep: simulated seconds per wall second).
        params: PX4 parameters set at boot (PX4_PARAM_<name> environment), e.g. {"BF_EN": 0}.
        home: SIH start point (lat deg, lon deg, alt m AMSL); default the project's SITL home.
        binary: px4 executable (default: the one `make px4-sitl` built).
        start_timeout_s: wall-clock bound for the boot.
        lock_timeout_s: how long to wait for another instance on this machine to finish.
    """

    workdir: Path
    speed: float = 4.0
    params: dict[str, float | int] = field(default_factory=dict)
    home: tuple[float, float, float] = DEFAULT_HOME
    binary: Path | None = None
    start_timeout_s: float = 90.0
    lock_timeout_s: float = 600.0
    ports: Px4Ports = field(default_factory=Px4Ports)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and 0.1 <= self.speed <= 20.0):
            raise Px4SitlError(f"speed: {self.speed!r} must be in [0.1, 20] (PX4_SIM_SPEED_FACTOR)")
        for k, v in self.params.items():
            if not (isinstance(k, str) and k.isupper() and 0 < len(k) <= 16):
                raise Px4SitlError(f"params: {k!r} is not a PX4 parameter name (upper case, <= 16 chars)")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise Px4SitlError(f"params[{k}]: {v!r} is not a finite number")
        self.workdir = Path(self.workdir)
        self._proc: subprocess.Popen[bytes] | None = None
        self._lock: IO[str] | None = None
        self._console: IO[bytes] | None = None
        self._reader: threading.Thread | None = None
        self.started_wall: float = math.nan

    # -- lifecycle ---------------------------------------------------------------------------
    def start(self) -> "Px4Sitl":
        binary = Path(self.binary) if self.binary else built_binary()
        if binary is None or not binary.is_file():
            why = ("the patched PX4 SITL is not built: run `make px4-sitl`" if sources_available()
                   else HOW_TO_GET)
            raise Px4SitlError(why)
        build_dir = binary.parent.parent
        if self._lock is None:
            self.acquire()
        if self.workdir.exists():
            shutil.rmtree(self.workdir)
        self.workdir.mkdir(parents=True)
        env = {k: v for k, v in os.environ.items() if not k.startswith("PX4_PARAM_")}
        env.update(PX4_SIM_MODEL="sihsim_quadx", PX4_SIMULATOR="sihsim", HEADLESS="1",
                   PX4_SIM_SPEED_FACTOR=f"{self.speed:g}")
        boot = {"SIH_LOC_LAT0": self.home[0], "SIH_LOC_LON0": self.home[1], "SIH_LOC_H0": self.home[2]}
        boot.update(self.params)
        for k, v in boot.items():
            env[f"PX4_PARAM_{k}"] = f"{v:.9g}" if isinstance(v, float) else str(v)
        self._console = open(self.workdir / "console.log", "wb")
        self._proc = subprocess.Popen([str(binary), "-d", "-w", str(self.workdir), str(build_dir / "etc")],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                      env=env, start_new_session=True)
        self._ready = threading.Event()
        self._reader = threading.Thread(target=self._pump, daemon=True)
        self._reader.start()
        deadline = time.monotonic() + self.start_timeout_s
        while not self._ready.wait(0.1):
            if self._proc.poll() is not None or time.monotonic() > deadline:
                code = self._proc.poll()
                self.stop()
                raise Px4SitlError(f"PX4 SITL did not boot ({'exit ' + str(code) if code is not None else 'timeout'}); "
                                   f"console: {self.workdir / 'console.log'}:\n{self.console_tail()}")
        self.started_wall = time.monotonic()
        return self

    def acquire(self) -> None:
        """Take the machine-wide instance lock (start() does; call it earlier to reserve the
        fixed ports before starting clients that bind them)."""
        if self._lock is not None:
            return
        self._lock = open(LOCK_PATH, "w")
        t_lock = time.monotonic()
        while True:
            try:
                fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() - t_lock > self.lock_timeout_s:
                    self._lock.close()
                    self._lock = None
                    raise Px4SitlError(f"another PX4 SITL held {LOCK_PATH} for {self.lock_timeout_s:g} s "
                                       "(fixed ports 14540/14550: one instance at a time)") from None
                time.sleep(0.5)

    def _pump(self) -> None:
        assert self._proc is not None and self._proc.stdout is not None
        for line in iter(self._proc.stdout.readline, b""):
            if self._console is not None and not self._console.closed:
                self._console.write(line)
                self._console.flush()
            if b"Startup script returned successfully" in line:
                self._ready.set()

    def console_tail(self, n: int = 30) -> str:
        p = self.workdir / "console.log"
        return "".join(p.read_text(errors="replace").splitlines(keepends=True)[-n:]) if p.exists() else ""

    @property
    def running(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def command(self, *args: str, timeout_s: float = 20.0) -> str:
        """Run a PX4 shell command through its client (e.g. ``command("param", "set", "BF_EN", "0")``)."""
        binary = Path(self.binary) if self.binary else built_binary()
        assert binary is not None
        client = binary.parent / f"px4-{args[0]}"
        if not client.exists():
            raise Px4SitlError(f"no PX4 client for command {args[0]!r} ({client})")
        r = subprocess.run([str(client), *args[1:]], cwd=self.workdir, capture_output=True, text=True,
                           timeout=timeout_s)
        if r.returncode != 0:
            raise Px4SitlError(f"PX4 command {' '.join(args)!r} failed: {r.stdout}{r.stderr}")
        return r.stdout

    def stop(self, timeout_s: float = 15.0) -> int | None:
        """Close the ULog (logger stop), then end PX4 (SIGTERM, SIGKILL after timeout_s)."""
        code = None
        if self._proc is not None:
            if self._proc.poll() is None:
                try:
                    self.command("logger", "stop", timeout_s=5.0)
                except (Px4SitlError, subprocess.TimeoutExpired, AssertionError):
                    pass
                time.sleep(0.3)
                try:
                    os.killpg(self._proc.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
            try:
                code = self._proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(self._proc.pid, signal.SIGKILL)
                code = self._proc.wait(timeout=5)
            if self._reader is not None:
                self._reader.join(timeout=5)
            self._proc = None
        if self._console is not None:
            self._console.close()
            self._console = None
        if self._lock is not None:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None
        return code

    def __enter__(self) -> "Px4Sitl":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    # -- outputs -----------------------------------------------------------------------------
    @property
    def log_dir(self) -> Path:
        """PX4's log folder of this run (``<workdir>/log/<date>/*.ulg``)."""
        return self.workdir / "log"

    def ulog_files(self) -> list[Path]:
        return sorted(self.log_dir.rglob("*.ulg"), key=lambda p: p.stat().st_mtime)


def default_build() -> Px4BuildConfig:
    return Px4BuildConfig()
