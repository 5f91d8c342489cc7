"""The Ndirect codec: golden frames from the protocol page, round trips, resynchronisation."""

from __future__ import annotations

import serial
from hypothesis import example, given, settings
from hypothesis import strategies as st

from missionctl.robots.nomad.codec import (
    Command,
    Frame,
    FrameReader,
    Op,
    PositionData,
    State,
    StateMask,
    command_layout,
    decode_command,
    decode_s16,
    decode_s32,
    decode_state,
    encode_command,
    encode_frame,
    encode_s16,
    encode_s32,
    encode_state,
)
from missionctl.robots.nomad.link import NdirectLink


def test_golden_frames_from_the_protocol_page() -> None:
    assert encode_command(Op.GS) == bytes.fromhex("01 02 00 07 0A 5C")
    assert encode_command(Op.ST) == bytes.fromhex("01 02 00 09 0C 5C")
    assert encode_command(Op.CONF_TM, 2) == bytes.fromhex("01 03 00 12 02 18 5C")
    assert encode_command(Op.VM, 100, -50, 0) == bytes.fromhex("01 08 00 05 64 00 32 80 00 00 24 5C")


def test_integers_are_sign_magnitude_not_twos_complement() -> None:
    assert encode_s16(-50) == bytes((0x32, 0x80))
    assert encode_s16(-300) == bytes((0x2C, 0x81))
    assert decode_s16(bytes((0x00, 0x80))) == 0  # "minus zero"
    assert encode_s32(-1) == bytes((1, 0, 0, 0x80))


def test_full_mask_state_is_50_bytes_so_len_is_52() -> None:
    data = encode_state(State(), StateMask())
    assert len(data) == 50
    assert encode_frame(Op.GS, data)[1] == 52


@given(st.integers(-0x7FFF, 0x7FFF))
def test_s16_round_trip(n: int) -> None:
    assert decode_s16(encode_s16(n)) == n


@given(st.integers(-0x7FFFFFFF, 0x7FFFFFFF))
def test_s32_round_trip(n: int) -> None:
    assert decode_s32(encode_s32(n)) == n


_ARG = {
    "U": st.integers(0, 0xFFFF), "S": st.integers(-0x7FFF, 0x7FFF), "B": st.integers(0, 255),
    "O": st.lists(st.integers(0, 15), max_size=16).map(tuple),
    "T": st.text(st.characters(min_codepoint=1, max_codepoint=127), max_size=120),
}
commands = st.sampled_from([op for op in Op if op != Op.NAK]).flatmap(
    lambda op: st.tuples(*[_ARG[k] for k in command_layout(op)]).map(lambda args: Command(op, args)))


@given(commands)
def test_every_command_round_trips_through_the_wire(cmd: Command) -> None:
    frames = FrameReader().feed(encode_command(cmd.op, *cmd.args))
    assert len(frames) == 1
    assert decode_command(frames[0]) == cmd


masks = st.builds(StateMask, infrared=st.integers(0, 0xFFFF), sonar=st.integers(0, 0xFFFF),
                  **{name: st.booleans() for name in ("bumper", "config_x", "config_y", "config_steer",
                                                      "config_turret", "vel_trans", "vel_steer", "vel_turret",
                                                      "laser", "compass", "pos_infrared", "pos_sonar",
                                                      "pos_bumper", "pos_laser", "pos_compass")})
s16 = st.integers(-0x7FFF, 0x7FFF)
positions = st.builds(PositionData, *[st.integers(-0x7FFFFFFF, 0x7FFFFFFF)] * 9)


@st.composite
def masked_states(draw: st.DrawFn) -> tuple[StateMask, State, bool]:
    mask = draw(masks)
    on = lambda flag, value: draw(value) if flag else None  # noqa: E731
    state = State(
        infrared={i: draw(st.integers(0, 15)) for i in range(16) if mask.infrared >> i & 1},
        sonar={i: draw(st.integers(0, 255)) for i in range(16) if mask.sonar >> i & 1},
        bumpers=on(mask.bumper, st.integers(0, (1 << 20) - 1)),
        x=on(mask.config_x, s16), y=on(mask.config_y, s16), steer=on(mask.config_steer, st.integers(0, 3599)),
        turret=on(mask.config_turret, s16), v_trans=on(mask.vel_trans, s16), v_steer=on(mask.vel_steer, s16),
        v_turret=on(mask.vel_turret, s16), compass=on(mask.compass, s16),
        laser=on(mask.laser, st.lists(st.tuples(s16, s16), max_size=5).map(tuple)),
        pos_infrared=on(mask.pos_infrared, positions), pos_sonar=on(mask.pos_sonar, positions),
        pos_bumper=on(mask.pos_bumper, positions), pos_laser=on(mask.pos_laser, positions),
        pos_compass=on(mask.pos_compass, positions),
        motor_status=draw(st.integers(0, 7)), time_ms=draw(st.integers(0, 0x7FFFFFFF)),
        cpu_voltage_raw=draw(st.integers(0, 255)), motor_voltage_raw=draw(st.integers(0, 255)))
    return mask, state, draw(st.booleans())


@settings(max_examples=150, deadline=None)
@given(masked_states())
def test_state_replies_round_trip_under_random_masks(case: tuple[StateMask, State, bool]) -> None:
    mask, state, msb_first = case
    assert StateMask.decode(mask.encode()) == mask
    data = encode_state(state, mask, bumper_msb_first=msb_first)
    assert len(data) == mask.state_length(len(state.laser or ()))
    assert decode_state(data, mask, bumper_msb_first=msb_first) == state


def test_bumper_byte_order_is_a_setting() -> None:
    mask = StateMask()
    data = encode_state(State(bumpers=0x000001), mask, bumper_msb_first=True)
    assert decode_state(data, mask, bumper_msb_first=True).bumpers == 1
    assert decode_state(data, mask, bumper_msb_first=False).bumpers == 0x010000


@given(st.lists(commands, min_size=1, max_size=6), st.binary(max_size=12), st.integers(0, 5))
# the damaged opcode byte 0x01 looks like a start whose length (0x1000) is rejected in turn; that rejection
# used to make the reader forget it was inside the damaged frame, and wait for a "frame" swallowing the good one
@example([Command(Op.AC, (0, 256, 14))], b"", 2)
def test_reader_resynchronises_after_stray_and_corrupt_bytes(cmds: list[Command], junk: bytes, flip: int) -> None:
    faults: list[tuple[str, str]] = []
    reader = FrameReader(lambda kind, detail: faults.append((kind, detail)))
    good = [encode_command(c.op, *c.args) for c in cmds]
    damaged = bytearray(good[0])
    damaged[3 + flip % (len(damaged) - 4)] ^= 0x10  # opcode, payload or checksum byte
    junk = junk.replace(b"\x01", b"")
    stream = junk + bytes(damaged) + b"".join(good)
    got = []
    for i in range(0, len(stream), 7):  # arrives in pieces
        got += reader.feed(stream[i:i + 7])
    assert [decode_command(f) for f in got] == cmds
    assert [kind for kind, _ in faults if kind != "stray"] == ["checksum"], "one damaged frame, one fault"
    assert bool(junk) == any(kind == "stray" for kind, _ in faults)


def test_one_corrupted_frame_is_one_fault() -> None:
    faults: list[tuple[str, str]] = []
    reader = FrameReader(lambda kind, detail: faults.append((kind, detail)))
    bad = bytearray(encode_command(Op.VM, 100, -50, 0))
    bad[5] ^= 0x04
    assert reader.feed(bytes(bad) + encode_command(Op.GS)) == [Frame(Op.GS)]
    assert [kind for kind, _ in faults] == ["checksum"]


def test_link_over_loop_url_gets_its_echo_as_the_reply() -> None:
    port = serial.serial_for_url("loop://", timeout=0.05)
    link = NdirectLink(port, reply_timeout=0.5)
    assert link.transact(Op.VM, 10, 20, 20) == Frame(Op.VM, encode_command(Op.VM, 10, 20, 20)[4:-2])
    link.close()
