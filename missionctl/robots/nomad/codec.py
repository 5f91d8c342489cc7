"""The Ndirect wire protocol of the Nomad 200: frames, integers, payloads, state replies.

Pure bytes in, values out (see docs/nomad.md): no
I/O here, so the host driver and the software robot share one codec and the
round trips can be tested exhaustively. A frame is
``0x01 | len_lo len_hi | opcode | payload | checksum | 0x5C``; there is no
byte stuffing, so ``FrameReader`` finds frames by their length and
resynchronises on the next 0x01 when a checksum or an end byte is wrong.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from enum import IntEnum

from missionctl.events import LinkFaultKind

START, END = 0x01, 0x5C
#: the reference host wrote only the low length byte: keep frames under 256 bytes
MAX_FRAME = 255
MAX_PAYLOAD = MAX_FRAME - 6
#: a sonar reading of 255 inches means no echo
SONAR_NO_ECHO = 255
#: an infrared reading of 15 inches means no return
IR_NO_RETURN = 15

FaultHandler = Callable[[LinkFaultKind, str], None]


class Op(IntEnum):
    """Opcodes (decimal, as in the protocol table)."""

    AC = 1
    SP = 2
    PR = 3
    PA = 4
    VM = 5
    CT = 6
    GS = 7
    NAK = 8
    ST = 9
    LP = 10
    TK = 11
    DP = 12
    ZR = 13
    CONF_IR = 14
    CONF_SN = 15
    CONF_CP = 16
    CONF_TM = 18
    GET_IR = 19
    GET_SN = 20
    GET_RC = 21
    GET_RV = 22
    GET_RA = 23
    GET_CP = 24
    GET_LS = 25
    SETUP_LS = 26
    GET_BP = 27
    DA = 30
    WS = 31
    MV = 43


#: commands whose reply is the full state (every command but CONF_CP and the GET_* family)
STATE_REPLY_OPS = frozenset({Op.AC, Op.SP, Op.PR, Op.PA, Op.VM, Op.MV, Op.CT, Op.GS, Op.ST, Op.LP, Op.DP,
                             Op.DA, Op.WS, Op.ZR, Op.TK, Op.CONF_IR, Op.CONF_SN, Op.CONF_TM})


class FrameError(ValueError):
    """A payload that does not have the shape its opcode (or the mask) requires."""


# --- integers -------------------------------------------------------------

def encode_s16(n: int) -> bytes:
    """Sign-magnitude 16-bit little-endian: the robot's own format, not two's complement."""
    m = abs(n)
    if m > 0x7FFF:
        raise ValueError(f"{n} does not fit a signed 16-bit Ndirect integer")
    return bytes((m & 0xFF, (m >> 8) | (0x80 if n < 0 else 0)))


def decode_s16(b: bytes, at: int = 0) -> int:
    m = b[at] | (b[at + 1] & 0x7F) << 8
    return -m if b[at + 1] & 0x80 else m


def encode_u16(n: int) -> bytes:
    if not 0 <= n <= 0xFFFF:
        raise ValueError(f"{n} does not fit an unsigned 16-bit Ndirect integer")
    return bytes((n & 0xFF, n >> 8))


def decode_u16(b: bytes, at: int = 0) -> int:
    return b[at] | b[at + 1] << 8


def encode_s32(n: int) -> bytes:
    """Sign-magnitude 32-bit little-endian (position data), sign on bit 31."""
    m = abs(n)
    if m > 0x7FFFFFFF:
        raise ValueError(f"{n} does not fit a signed 32-bit Ndirect integer")
    return (m | (0x80000000 if n < 0 else 0)).to_bytes(4, "little")


def decode_s32(b: bytes, at: int = 0) -> int:
    v = int.from_bytes(b[at:at + 4], "little")
    return -(v & 0x7FFFFFFF) if v & 0x80000000 else v


def encode_u32(n: int) -> bytes:
    if not 0 <= n <= 0xFFFFFFFF:
        raise ValueError(f"{n} does not fit an unsigned 32-bit Ndirect integer")
    return n.to_bytes(4, "little")


def decode_u32(b: bytes, at: int = 0) -> int:
    return int.from_bytes(b[at:at + 4], "little")


# --- frames ---------------------------------------------------------------

@dataclass(frozen=True)
class Frame:
    """One frame as it travels: an opcode and its raw payload."""

    op: int
    payload: bytes = b""


def checksum(data: bytes | bytearray) -> int:
    """Sum of the bytes from the leading 0x01 through the last payload byte, mod 256."""
    return sum(data) & 0xFF


def encode_frame(op: int, payload: bytes = b"") -> bytes:
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"a {len(payload)}-byte payload makes a frame of 256 bytes or more")
    n = len(payload) + 2
    head = bytes((START, n & 0xFF, n >> 8, op)) + payload
    return head + bytes((checksum(head), END))


def frame_size(payload_len: int) -> int:
    """Bytes on the wire for a frame with this much payload."""
    return payload_len + 6


class FrameReader:
    """Frames out of a byte stream, resynchronising on stray bytes and bad frames.

    Every byte that cannot be part of a good frame is reported once through
    ``on_fault(kind, detail)`` with kind ``stray``, ``checksum`` or
    ``framing``; the bytes inside a rejected frame are not reported again as
    stray, so one corrupted reply is one fault.
    """

    def __init__(self, on_fault: FaultHandler | None = None):
        self._buf = bytearray()
        self._on_fault = on_fault or (lambda kind, detail: None)
        self._quiet = 0  # bytes still belonging to the last rejected frame

    @property
    def pending(self) -> int:
        """Bytes held back: the beginning of a frame not yet complete."""
        return len(self._buf)

    def feed(self, data: bytes) -> list[Frame]:
        self._buf += data
        out: list[Frame] = []
        buf = self._buf
        while buf:
            i = buf.find(START)
            if i < 0:
                self._drop(len(buf))
                break
            if i:
                self._drop(i)
            if len(buf) < 3:
                break
            n = buf[1] | buf[2] << 8
            if not 2 <= n <= MAX_FRAME - 4:
                self._reject("framing", f"impossible length {n}", 3)
                continue
            if len(buf) < n + 4:
                if self._quiet and self._resync_ahead():
                    continue
                break
            if buf[n + 3] != END:
                self._reject("framing", f"frame of opcode {buf[3]} ends with 0x{buf[n + 3]:02X}, not 0x5C", n + 4)
                continue
            if checksum(buf[:n + 2]) != buf[n + 2]:
                self._reject("checksum", f"bad checksum in a frame of opcode {buf[3]}", n + 4)
                continue
            out.append(Frame(buf[3], bytes(buf[4:n + 2])))
            del buf[:n + 4]
            self._quiet = 0
        return out

    def _resync_ahead(self) -> bool:
        """After a rejected frame, prefer a complete good frame further on to a start still incomplete.

        (A byte inside a corrupted frame may look like a start whose length
        reaches past the good frames that follow.)
        """
        buf = self._buf
        j = buf.find(START, 1)
        while j >= 0:
            if len(buf) - j >= 6:
                n = buf[j + 1] | buf[j + 2] << 8
                if 2 <= n <= MAX_FRAME - 4 and len(buf) - j >= n + 4 and buf[j + n + 3] == END \
                        and checksum(buf[j:j + n + 2]) == buf[j + n + 2]:
                    self._drop(j)
                    return True
            j = buf.find(START, j + 1)
        return False

    def discard(self) -> None:
        """Give up on a partial frame (the host does before each command)."""
        if self._buf:
            self._drop(len(self._buf))

    def _reject(self, kind: LinkFaultKind, detail: str, size: int) -> None:
        """Drop the rejected start; the rest of its frame is quiet, as is what remains of an enclosing one.

        (A byte inside a corrupted frame may look like a start whose own frame
        is rejected in turn: that is no new fault, and the reader must still
        know it is inside the first frame.)
        """
        if not self._quiet:
            self._on_fault(kind, detail)
        del self._buf[:1]
        self._quiet = max(self._quiet - 1, size - 1)

    def _drop(self, k: int) -> None:
        quiet = min(k, self._quiet)
        self._quiet -= quiet
        if k > quiet:
            self._on_fault("stray", f"{k - quiet} stray byte(s) discarded")
        del self._buf[:k]


# --- command payloads -----------------------------------------------------

# U u16, S s16, B u8, O firing order (16 bytes, 255 ends the list), T text + NUL
_LAYOUT: dict[Op, str] = {
    Op.AC: "UUU", Op.SP: "UUU", Op.PR: "SSS", Op.PA: "SSS", Op.VM: "SSS", Op.CT: "BBBBBBB",
    Op.TK: "T", Op.DP: "SS", Op.CONF_IR: "BO", Op.CONF_SN: "BO", Op.CONF_CP: "B", Op.CONF_TM: "B",
    Op.DA: "SS", Op.WS: "BBBB", Op.MV: "USUSUS",
}


def command_layout(op: Op) -> str:
    """The payload layout of a command (empty for the bare ones: GS, ST, ZR, GET_*...)."""
    return _LAYOUT.get(op, "")


@dataclass(frozen=True)
class Command:
    """A decoded host command: opcode and its arguments in protocol units."""

    op: Op
    args: tuple = ()


def encode_command(op: Op, *args: object) -> bytes:
    """The frame of a command, e.g. ``encode_command(Op.VM, 100, -50, 0)``."""
    layout = command_layout(op)
    if len(args) != len(layout):
        raise ValueError(f"{op.name} takes {len(layout)} argument(s), got {len(args)}")
    out = bytearray()
    for kind, a in zip(layout, args):
        if kind == "U":
            out += encode_u16(a)  # type: ignore[arg-type]
        elif kind == "S":
            out += encode_s16(a)  # type: ignore[arg-type]
        elif kind == "B":
            if not 0 <= a <= 255:  # type: ignore[operator]
                raise ValueError(f"{a} does not fit a byte")
            out.append(a)  # type: ignore[arg-type]
        elif kind == "O":
            order = list(a)  # type: ignore[call-overload]
            if len(order) > 16 or any(not 0 <= s < 16 for s in order):
                raise ValueError(f"a firing order lists up to 16 sensors 0..15, got {order}")
            out += bytes(order + [255] * (16 - len(order)))
        else:  # T
            text = str(a).encode("ascii", "replace")
            if 0 in text:
                raise ValueError("speech text cannot contain NUL")
            out += text + b"\x00"
    return encode_frame(op, bytes(out))


def decode_command(frame: Frame) -> Command:
    """A received frame as a command; FrameError if its payload has the wrong shape."""
    try:
        op = Op(frame.op)
    except ValueError:
        raise FrameError(f"unknown opcode {frame.op}") from None
    p, at = frame.payload, 0
    args: list[int | tuple[int, ...] | str] = []
    try:
        for kind in command_layout(op):
            if kind == "U":
                args.append(decode_u16(p, at))
                at += 2
            elif kind == "S":
                args.append(decode_s16(p, at))
                at += 2
            elif kind == "B":
                args.append(p[at])
                at += 1
            elif kind == "O":
                raw = p[at:at + 16]
                if len(raw) != 16:
                    raise IndexError
                order = []
                for s in raw:
                    if s == 255:
                        break
                    order.append(s)
                args.append(tuple(order))
                at += 16
            else:
                end = p.index(0, at)
                args.append(p[at:end].decode("ascii", "replace"))
                at = end + 1
    except (IndexError, ValueError):
        raise FrameError(f"{op.name} payload of {len(p)} byte(s) is too short") from None
    if at != len(p):
        raise FrameError(f"{op.name} payload has {len(p) - at} byte(s) too many")
    return Command(op, tuple(args))


# --- the state reply ------------------------------------------------------

@dataclass(frozen=True)
class StateMask:
    """Which parts the state reply carries (the 7 bytes of CT)."""

    infrared: int = 0xFFFF  # bit i: infrared i
    sonar: int = 0xFFFF  # bit i: sonar i
    bumper: bool = True
    config_x: bool = True
    config_y: bool = True
    config_steer: bool = True
    config_turret: bool = True
    vel_trans: bool = True
    vel_steer: bool = True
    vel_turret: bool = True
    laser: bool = False
    compass: bool = True
    pos_infrared: bool = False
    pos_sonar: bool = False
    pos_bumper: bool = False
    pos_laser: bool = False
    pos_compass: bool = False

    _B4 = ("bumper", "config_x", "config_y", "config_steer", "config_turret", "vel_trans", "vel_steer", "vel_turret")
    _B6 = ("compass", "pos_infrared", "pos_sonar", "pos_bumper", "pos_laser", "pos_compass")

    def encode(self) -> tuple[int, ...]:
        """The 7 CT argument bytes."""
        b4 = sum(1 << i for i, name in enumerate(self._B4) if getattr(self, name))
        b6 = sum(1 << i for i, name in enumerate(self._B6) if getattr(self, name))
        return (self.infrared & 0xFF, self.infrared >> 8, self.sonar & 0xFF, self.sonar >> 8, b4,
                int(self.laser), b6)

    @classmethod
    def decode(cls, b: Sequence[int]) -> StateMask:
        kw: dict[str, object] = {name: bool(b[4] >> i & 1) for i, name in enumerate(cls._B4)}
        kw.update({name: bool(b[6] >> i & 1) for i, name in enumerate(cls._B6)})
        return cls(infrared=b[0] | b[1] << 8, sonar=b[2] | b[3] << 8, laser=bool(b[5] & 1), **kw)  # type: ignore[arg-type]

    def state_length(self, laser_points: int = 0) -> int:
        """Bytes of state data a reply carries under this mask."""
        ir = bin(self.infrared).count("1")
        n = (ir + 1) // 2 + bin(self.sonar).count("1") + 3 * self.bumper
        n += 2 * sum((self.config_x, self.config_y, self.config_steer, self.config_turret,
                      self.vel_trans, self.vel_steer, self.vel_turret, self.compass))
        n += (2 + 4 * laser_points) * self.laser
        n += POSITION_DATA_LEN * sum((self.pos_infrared, self.pos_sonar, self.pos_bumper, self.pos_laser,
                                      self.pos_compass))
        return n + 7  # motor status, time, two voltages


@dataclass(frozen=True)
class PositionData:
    """Where the robot was when a sensor group was read (9 signed 32-bit values)."""

    x: int = 0
    y: int = 0
    steer: int = 0
    turret: int = 0
    v_trans: int = 0
    v_steer: int = 0
    v_turret: int = 0
    config_time: int = 0
    sensing_time: int = 0


POSITION_DATA_LEN = 36


@dataclass(frozen=True)
class State:
    """The robot's state reply in protocol units; None (or absent entries) where the mask left it out.

    ``infrared``/``sonar`` map sensor number to reading (inches); ``bumpers``
    has bit i set while bumper i is in contact; ``laser`` is a list of
    (x, y) points (its layout on the real robot is not documented).
    """

    infrared: dict[int, int] = field(default_factory=dict)
    sonar: dict[int, int] = field(default_factory=dict)
    bumpers: int | None = None
    x: int | None = None
    y: int | None = None
    steer: int | None = None
    turret: int | None = None
    v_trans: int | None = None
    v_steer: int | None = None
    v_turret: int | None = None
    compass: int | None = None
    laser: tuple[tuple[int, int], ...] | None = None
    pos_infrared: PositionData | None = None
    pos_sonar: PositionData | None = None
    pos_bumper: PositionData | None = None
    pos_laser: PositionData | None = None
    pos_compass: PositionData | None = None
    motor_status: int = 0
    time_ms: int = 0
    cpu_voltage_raw: int = 0
    motor_voltage_raw: int = 0

    @property
    def cpu_voltage(self) -> float:
        return (2 + self.cpu_voltage_raw * 3 / 255) * (12.0 / 5)

    @property
    def motor_voltage(self) -> float:
        return (2 + self.motor_voltage_raw * 3 / 255) * (12.85 / 5)


#: the 16-bit words of the state reply, in order: (mask bit, State field)
_WORDS = (("config_x", "x"), ("config_y", "y"), ("config_steer", "steer"), ("config_turret", "turret"),
          ("vel_trans", "v_trans"), ("vel_steer", "v_steer"), ("vel_turret", "v_turret"), ("compass", "compass"))


def _bits(mask: int) -> list[int]:
    return [i for i in range(16) if mask >> i & 1]


def encode_position(p: PositionData | None) -> bytes:
    """Position data: 9 sign-magnitude 32-bit values (zeros when absent)."""
    p = p or PositionData()
    return b"".join(encode_s32(getattr(p, f.name)) for f in fields(PositionData))


def encode_state(state: State, mask: StateMask, *, bumper_msb_first: bool = True) -> bytes:
    """The state data of a reply, each part only where ``mask`` enables it (missing values send 0)."""
    out = bytearray()
    nibbles = [state.infrared.get(i, IR_NO_RETURN) & 0x0F for i in _bits(mask.infrared)]
    if len(nibbles) % 2:
        nibbles.append(0)
    out += bytes(lo | hi << 4 for lo, hi in zip(nibbles[::2], nibbles[1::2]))
    if mask.pos_infrared:
        out += encode_position(state.pos_infrared)
    out += bytes(state.sonar.get(i, SONAR_NO_ECHO) for i in _bits(mask.sonar))
    if mask.pos_sonar:
        out += encode_position(state.pos_sonar)
    if mask.bumper:
        raw = (state.bumpers or 0).to_bytes(3, "big" if bumper_msb_first else "little")
        out += raw
    if mask.pos_bumper:
        out += encode_position(state.pos_bumper)
    for bit, key in _WORDS:
        if getattr(mask, bit):
            out += encode_s16(getattr(state, key) or 0)
    if mask.pos_compass:
        out += encode_position(state.pos_compass)
    if mask.laser:
        points = state.laser or ()
        out += encode_u16(len(points)) + b"".join(encode_s16(x) + encode_s16(y) for x, y in points)
    if mask.pos_laser:
        out += encode_position(state.pos_laser)
    out.append(state.motor_status)
    out += encode_u32(state.time_ms)
    out += bytes((state.cpu_voltage_raw, state.motor_voltage_raw))
    return bytes(out)


def decode_state(data: bytes, mask: StateMask, *, bumper_msb_first: bool = True) -> State:
    """A state reply's data parsed by the mask in force; FrameError if the length is wrong."""
    at = 0
    kw: dict[str, object] = {}

    def take(n: int) -> bytes:
        nonlocal at
        if at + n > len(data):
            raise FrameError(f"state reply of {len(data)} byte(s) is too short for its mask")
        chunk = data[at:at + n]
        at += n
        return chunk

    def pos() -> PositionData:
        raw = take(POSITION_DATA_LEN)
        return PositionData(*(decode_s32(raw, 4 * i) for i in range(9)))

    ir = _bits(mask.infrared)
    raw = take((len(ir) + 1) // 2)
    kw["infrared"] = {s: (raw[k // 2] >> (4 * (k % 2))) & 0x0F for k, s in enumerate(ir)}
    if mask.pos_infrared:
        kw["pos_infrared"] = pos()
    sn = _bits(mask.sonar)
    kw["sonar"] = dict(zip(sn, take(len(sn))))
    if mask.pos_sonar:
        kw["pos_sonar"] = pos()
    if mask.bumper:
        kw["bumpers"] = int.from_bytes(take(3), "big" if bumper_msb_first else "little")
    if mask.pos_bumper:
        kw["pos_bumper"] = pos()
    for bit, key in _WORDS:
        if getattr(mask, bit):
            kw[key] = decode_s16(take(2))
    if mask.pos_compass:
        kw["pos_compass"] = pos()
    if mask.laser:
        n = decode_u16(take(2))
        raw = take(4 * n)
        kw["laser"] = tuple((decode_s16(raw, 4 * i), decode_s16(raw, 4 * i + 2)) for i in range(n))
    if mask.pos_laser:
        kw["pos_laser"] = pos()
    tail = take(7)
    if at != len(data):
        raise FrameError(f"state reply has {len(data) - at} byte(s) more than its mask explains")
    return State(motor_status=tail[0], time_ms=decode_u32(tail, 1), cpu_voltage_raw=tail[5],
                 motor_voltage_raw=tail[6], **kw)  # type: ignore[arg-type]
