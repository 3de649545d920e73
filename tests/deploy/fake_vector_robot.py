"""A fake Anki Vector for tests: the SDK's own gRPC service, over TLS, on 127.0.0.1.

The unmodified ``anki_vector`` SDK (PyPI ``wirepod-vector-sdk``) connects to it exactly as it connects to
a robot: it pins the self-signed certificate (whose name is the robot's name), sends the guid as a bearer
token, checks the protocol version, opens the behaviour-control and event streams, and waits for a first
``robot_state`` event. The fake implements only the RPCs the SDK calls on connect, behaviour control,
wheel motors, battery and disconnect; every other RPC answers ``UNIMPLEMENTED`` (the servicer's default).

Tread commands are integrated into a differential-drive pose (exact arcs between commands, speeds held
until the next command, as a Vector does), so tests can check motion. Faults can be injected: a hang
(the robot stops answering), a disconnect (the server stops), a loss of behaviour control (the robot sends
``control_lost_event``) and an SDK exception (an RPC fails with a gRPC status).
"""

from __future__ import annotations

import asyncio
import configparser
import datetime
import math
import shutil
import subprocess
import threading
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import grpc
import numpy as np
from anki_vector.messaging import external_interface_pb2_grpc
from anki_vector.messaging import protocol as pb


def make_self_signed_cert(common_name: str) -> tuple[bytes, bytes]:
    """A self-signed certificate (and its private key) for ``common_name``, PEM-encoded.

    Uses the ``cryptography`` package when installed, else the ``openssl`` command.

    :param common_name: the name the SDK checks the certificate against (the robot's name, "Vector-XXXX").
    :return: ``(key_pem, cert_pem)``.
    """
    try:
        from cryptography import x509
        from cryptography.hazmat.primitives import hashes, serialization
        from cryptography.hazmat.primitives.asymmetric import ec
        from cryptography.x509.oid import NameOID
    except ImportError:
        return _make_cert_with_openssl(common_name)
    key = ec.generate_private_key(ec.SECP256R1())
    subject = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common_name)])
    now = datetime.datetime.now(datetime.UTC)
    cert = (
        x509.CertificateBuilder()
        .subject_name(subject)
        .issuer_name(subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.SubjectAlternativeName([x509.DNSName(common_name)]), critical=False)
        .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
        .sign(key, hashes.SHA256())
    )
    key_pem = key.private_bytes(
        serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
    )
    return key_pem, cert.public_bytes(serialization.Encoding.PEM)


def _make_cert_with_openssl(common_name: str) -> tuple[bytes, bytes]:
    openssl = shutil.which("openssl")
    if openssl is None:
        raise RuntimeError("the fake Vector needs the 'cryptography' package or the 'openssl' command")
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        key_path, cert_path = Path(tmp, "key.pem"), Path(tmp, "cert.pem")
        subprocess.run(
            [openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
            + ["-keyout", str(key_path), "-out", str(cert_path), "-days", "1"]
            + ["-subj", f"/CN={common_name}", "-addext", f"subjectAltName=DNS:{common_name}"],
            check=True,
            capture_output=True,
        )
        return key_path.read_bytes(), cert_path.read_bytes()


def integrate_treads(
    pose: np.ndarray, left_mm_s: float, right_mm_s: float, dt: float, track_width_mm: float
) -> np.ndarray:
    """Exact differential-drive motion for ``dt`` s at constant tread speeds.

    :param pose: ``[x_mm, y_mm, theta_rad]``.
    :param left_mm_s: left tread speed.
    :param right_mm_s: right tread speed.
    :param dt: duration in seconds.
    :param track_width_mm: distance between the treads.
    :return: the new pose (theta not wrapped).
    """
    x, y, theta = (float(p) for p in pose)
    v = 0.5 * (left_mm_s + right_mm_s)
    omega = (right_mm_s - left_mm_s) / track_width_mm
    if abs(omega) < 1e-12:
        return np.array([x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta])
    new_theta = theta + omega * dt
    radius = v / omega
    return np.array(
        [
            x + radius * (math.sin(new_theta) - math.sin(theta)),
            y - radius * (math.cos(new_theta) - math.cos(theta)),
            new_theta,
        ]
    )


class _Servicer(external_interface_pb2_grpc.ExternalInterfaceServicer):
    """The RPCs the SDK uses, answered from a :class:`FakeVector`'s state (runs on its event loop).

    Method names are the service's (CamelCase), as the generated base class requires.
    """

    def __init__(self, robot: FakeVector) -> None:
        self._robot = robot

    async def _enter(self, method: str, context: grpc.aio.ServicerContext) -> None:
        robot = self._robot
        robot._count(method)
        metadata = dict(context.invocation_metadata())
        if metadata.get("authorization") != f"Bearer {robot.guid}":
            await context.abort(grpc.StatusCode.UNAUTHENTICATED, "bad guid")
        await robot._wait_while_hung()
        failure = robot._take_failure(method)
        if failure is not None:
            await context.abort(failure, f"injected failure of {method}")

    async def ProtocolVersion(self, request, context):
        await self._enter("ProtocolVersion", context)
        return pb.ProtocolVersionResponse(
            result=pb.ProtocolVersionResponse.SUCCESS, host_version=pb.PROTOCOL_VERSION_CURRENT
        )

    async def SDKInitialization(self, request, context):
        await self._enter("SDKInitialization", context)
        return pb.SDKInitializationResponse(status=_ok())

    async def BehaviorControl(self, request_iterator, context):
        await self._enter("BehaviorControl", context)
        robot = self._robot
        outbox: asyncio.Queue = asyncio.Queue()
        robot._control_outboxes.add(outbox)

        async def read_requests() -> None:
            async for request in request_iterator:
                robot._count("BehaviorControl." + request.WhichOneof("request_type"))
                await robot._wait_while_hung()
                if request.HasField("control_request"):
                    if not robot.refuse_control:
                        robot._set_control(True)
                        outbox.put_nowait(pb.BehaviorControlResponse(control_granted_response={}))
                else:
                    robot._set_control(False)
                    outbox.put_nowait(pb.BehaviorControlResponse(control_lost_event={}))
            outbox.put_nowait(None)

        reader = asyncio.ensure_future(read_requests())
        try:
            while True:
                message = await outbox.get()
                if message is None:
                    return
                await robot._wait_while_hung()
                yield message
        finally:
            reader.cancel()
            robot._control_outboxes.discard(outbox)
            robot._set_control(False)

    async def EventStream(self, request, context):
        await self._enter("EventStream", context)
        robot = self._robot
        while True:
            await robot._wait_while_hung()
            x_mm, y_mm, theta = robot.pose()
            left, right = robot.treads
            state = pb.RobotState(
                pose=pb.PoseStruct(x=x_mm, y=y_mm, z=0.0, q0=math.cos(theta / 2), q3=math.sin(theta / 2), origin_id=1),
                pose_angle_rad=theta,
                left_wheel_speed_mmps=left,
                right_wheel_speed_mmps=right,
            )
            yield pb.EventResponse(status=_ok(), event=pb.Event(robot_state=state))
            await asyncio.sleep(robot.state_period)

    async def EnableFaceDetection(self, request, context):
        await self._enter("EnableFaceDetection", context)
        return pb.EnableFaceDetectionResponse(status=_ok())

    async def EnableMarkerDetection(self, request, context):
        await self._enter("EnableMarkerDetection", context)
        return pb.EnableMarkerDetectionResponse(status=_ok())

    async def GetCameraConfig(self, request, context):
        await self._enter("GetCameraConfig", context)
        return pb.CameraConfigResponse(focal_length_x=290.0, focal_length_y=290.0, center_x=320.0, center_y=180.0)

    async def DeleteCustomObjects(self, request, context):
        await self._enter("DeleteCustomObjects", context)
        return pb.DeleteCustomObjectsResponse(status=_ok())

    async def DriveWheels(self, request, context):
        await self._enter("DriveWheels", context)
        self._robot._command(request.left_wheel_mmps, request.right_wheel_mmps)
        return pb.DriveWheelsResponse(status=_ok())

    async def StopAllMotors(self, request, context):
        await self._enter("StopAllMotors", context)
        self._robot._command(0.0, 0.0)
        return pb.StopAllMotorsResponse(status=_ok())

    async def BatteryState(self, request, context):
        await self._enter("BatteryState", context)
        robot = self._robot
        return pb.BatteryStateResponse(
            status=_ok(), battery_level=robot.battery_level, battery_volts=robot.battery_volts
        )


def _ok() -> pb.ResponseStatus:
    return pb.ResponseStatus(code=pb.ResponseStatus.OK)


class FakeVector:
    """A fake Vector robot serving the SDK's ``ExternalInterface`` over TLS on a free 127.0.0.1 port.

    Use it as a context manager, or call :meth:`start` and :meth:`close`. :meth:`write_sdk_config` writes
    the ``sdk_config.ini`` section the SDK reads (point ``HOME`` at its folder).

    :param workdir: folder for the certificate (created if missing).
    :param name: the robot's name; the certificate is issued for it (the SDK checks it).
    :param serial: the robot's serial number (the ``sdk_config.ini`` section).
    :param guid: the token the SDK must present.
    :param track_width_mm: distance between the treads for the pose integration (Vector: ~46 mm).
    :param battery_volts: battery voltage reported.
    :param battery_level: battery level reported (``1`` low, ``2`` nominal, ``3`` full).
    :param state_period: seconds between ``robot_state`` events on the event stream.
    """

    def __init__(
        self,
        workdir: str | Path,
        name: str = "Vector-F4K3",
        serial: str = "00f4ke00",
        guid: str = "fake-guid-0123456789",
        track_width_mm: float = 46.0,
        battery_volts: float = 3.9,
        battery_level: int = 2,
        state_period: float = 0.05,
    ) -> None:
        if track_width_mm <= 0:
            raise ValueError(f"track_width_mm must be > 0, got {track_width_mm!r}")
        if state_period <= 0:
            raise ValueError(f"state_period must be > 0, got {state_period!r}")
        self.workdir = Path(workdir)
        self.name = name
        self.serial = serial
        self.guid = guid
        self.track_width_mm = float(track_width_mm)
        self.battery_volts = float(battery_volts)
        self.battery_level = int(battery_level)
        self.state_period = float(state_period)
        #: when True, control requests are never granted.
        self.refuse_control = False
        #: ``(monotonic time, left, right)`` of every tread command received (StopAllMotors gives 0, 0).
        self.commands: list[tuple[float, float, float]] = []
        self.cert_path = self.workdir / f"{name}.cert"
        self.port: int | None = None
        self._lock = threading.Lock()
        self._calls: Counter[str] = Counter()
        self._failures: dict[str, tuple[grpc.StatusCode, int | None]] = {}
        self._pose = np.zeros(3)
        self._pose_time = time.monotonic()
        self._treads = (0.0, 0.0)
        self._has_control = False
        self._control_outboxes: set[asyncio.Queue] = set()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._server: grpc.aio.Server | None = None
        self._unhung: asyncio.Event | None = None

    # -- lifecycle ---------------------------------------------------------------------------------------
    def start(self) -> FakeVector:
        """Generate the certificate, start the server; return ``self``."""
        if self._thread is not None:
            raise RuntimeError("FakeVector already started")
        self.workdir.mkdir(parents=True, exist_ok=True)
        key_pem, cert_pem = make_self_signed_cert(self.name)
        self.cert_path.write_bytes(cert_pem)
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, name=f"fake-{self.name}", daemon=True)
        self._thread.start()
        self._run(self._start_server(key_pem, cert_pem))
        return self

    async def _start_server(self, key_pem: bytes, cert_pem: bytes) -> None:
        self._unhung = asyncio.Event()
        self._unhung.set()
        self._server = grpc.aio.server()
        external_interface_pb2_grpc.add_ExternalInterfaceServicer_to_server(_Servicer(self), self._server)
        credentials = grpc.ssl_server_credentials([(key_pem, cert_pem)])
        self.port = self._server.add_secure_port("127.0.0.1:0", credentials)
        await self._server.start()

    def close(self) -> None:
        """Stop the server and its thread. Idempotent."""
        if self._thread is None:
            return
        self.disconnect()
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=5.0)
        self._loop.close()
        self._thread = None

    def __enter__(self) -> FakeVector:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _run(self, coro, timeout: float = 5.0):
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout)

    def _call_in_loop(self, fn: Callable[[], None]) -> None:
        async def wrapper() -> None:
            fn()

        self._run(wrapper())

    @property
    def address(self) -> str:
        """``"127.0.0.1:port"``."""
        return f"127.0.0.1:{self.port}"

    def write_sdk_config(self, home: str | Path, extra_sections: dict[str, dict[str, str]] | None = None) -> Path:
        """Write ``home/.anki_vector/sdk_config.ini`` with this robot's section (as wire-pod's setup does).

        :param home: the folder to use as ``HOME``.
        :param extra_sections: more sections (serial -> fields), e.g. for other fake robots.
        :return: the path of the file.
        """
        parser = configparser.ConfigParser()
        parser[self.serial] = self.sdk_config_section()
        for section, values in (extra_sections or {}).items():
            parser[section] = values
        path = Path(home) / ".anki_vector" / "sdk_config.ini"
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w") as stream:
            parser.write(stream)
        return path

    def sdk_config_section(self) -> dict[str, str]:
        """The fields of this robot's ``sdk_config.ini`` section (``port`` is the SDK's optional field)."""
        return {
            "cert": str(self.cert_path),
            "ip": "127.0.0.1",
            "port": str(self.port),
            "name": self.name,
            "guid": self.guid,
        }

    # -- state ---------------------------------------------------------------------------------------------
    def pose(self) -> np.ndarray:
        """``[x_mm, y_mm, theta_rad]`` integrated up to now (theta not wrapped)."""
        with self._lock:
            self._advance(time.monotonic())
            return self._pose.copy()

    @property
    def treads(self) -> tuple[float, float]:
        """The tread speeds last commanded, mm/s."""
        with self._lock:
            return self._treads

    @property
    def has_control(self) -> bool:
        """The SDK holds behaviour control."""
        with self._lock:
            return self._has_control

    def calls(self, method: str) -> int:
        """How many times RPC ``method`` was called (``"BehaviorControl.control_release"`` etc. too)."""
        with self._lock:
            return self._calls[method]

    def _advance(self, now: float) -> None:
        dt = now - self._pose_time
        if dt > 0:
            self._pose = integrate_treads(self._pose, *self._treads, dt, self.track_width_mm)
        self._pose_time = now

    def _command(self, left: float, right: float) -> None:
        now = time.monotonic()
        with self._lock:
            self._advance(now)
            self._treads = (float(left), float(right))
            self.commands.append((now, float(left), float(right)))

    def _count(self, method: str) -> None:
        with self._lock:
            self._calls[method] += 1

    def _set_control(self, value: bool) -> None:
        with self._lock:
            self._has_control = value

    def _take_failure(self, method: str) -> grpc.StatusCode | None:
        with self._lock:
            if method not in self._failures:
                return None
            code, count = self._failures[method]
            if count is not None:
                if count <= 1:
                    del self._failures[method]
                else:
                    self._failures[method] = (code, count - 1)
            return code

    async def _wait_while_hung(self) -> None:
        await self._unhung.wait()

    # -- fault injection -----------------------------------------------------------------------------------
    def hang(self) -> None:
        """Stop answering: every RPC and stream waits (the connection stays open) until :meth:`unhang`."""
        self._call_in_loop(self._unhung.clear)

    def unhang(self) -> None:
        """Answer again after :meth:`hang`."""
        self._call_in_loop(self._unhung.set)

    def disconnect(self) -> None:
        """Drop off the network: stop the server (open calls fail, new ones cannot connect)."""
        if self._server is not None:
            server, self._server = self._server, None
            self._call_in_loop(self._unhung.set)
            self._run(server.stop(grace=None))

    def take_control(self) -> None:
        """A higher-priority behaviour takes over: send ``control_lost_event`` on the control stream."""

        def lose() -> None:
            self._set_control(False)
            for outbox in self._control_outboxes:
                outbox.put_nowait(pb.BehaviorControlResponse(control_lost_event={}))

        self._call_in_loop(lose)

    def fail(self, method: str, code: grpc.StatusCode = grpc.StatusCode.INTERNAL, count: int | None = None) -> None:
        """Make RPC ``method`` (e.g. ``"DriveWheels"``) fail with ``code``; ``count=None``: every time."""
        if not hasattr(_Servicer, method):
            raise ValueError(f"unknown RPC {method!r}")
        with self._lock:
            self._failures[method] = (code, count)

    def clear_failures(self) -> None:
        """Undo :meth:`fail`."""
        with self._lock:
            self._failures.clear()
