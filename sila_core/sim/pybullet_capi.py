"""The control step's PyBullet calls made from compiled code, through PyBullet's C API.

A control step sets 15 PD targets, steps the physics and reads the 15 joint states. Through
pybullet's Python functions those two calls around the physics cost about 20 us, a fifth of a
physics step on a 10,000 steps/s host: `setJointMotorControlArray` copies each joint's
`b3JointInfo` (two 1 KiB name buffers) to find its dof indices, and `getJointStates` builds about
150 Python objects. `CControl` makes the same C calls those functions make, with the same values in
the same order (`examples/pybullet/pybullet.c` of Bullet 3.2.x), from numba, with the dof indices
looked up once. The server receives the same commands, so the physics is the same to the last bit
(`tests/test_pybullet_capi.py`).

pybullet exports its C API but not the handle of a client it connected. The handle is read from
pybullet's client table, `sPhysicsClients1`, found through the extension's ELF symbol table. Where
that is not possible (not an ELF build, a stripped or different build, pyelftools missing), or with
SILA_PYBULLET_CAPI=0 in the environment, `CControl.bind` returns None and `HandSim` keeps using
pybullet's Python functions; `unavailable_reason()` says why.
"""

from __future__ import annotations

import ctypes
import functools
import os
from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from sila_core.util.quiet_pybullet import pybullet as p

# EnumSharedMemoryServerStatus (SharedMemoryPublic.h): what a successful command answers.
_ACTUAL_STATE_UPDATE_COMPLETED = 21
_DESIRED_STATE_RECEIVED_COMPLETED = 25
_STEP_FORWARD_SIMULATION_COMPLETED = 26

# The C functions, in the order of the address array the kernels index.
_FUNCTIONS = (
    "b3SubmitClientCommandAndWaitStatus",  # 0
    "b3GetStatusType",  # 1
    "b3JointControlCommandInit2",  # 2
    "b3JointControlSetDesiredPosition",  # 3
    "b3JointControlSetKp",  # 4
    "b3JointControlSetDesiredVelocity",  # 5
    "b3JointControlSetKd",  # 6
    "b3JointControlSetMaximumForce",  # 7
    "b3InitStepSimulationCommand",  # 8
    "b3RequestActualStateCommandInit",  # 9
    "b3GetJointState",  # 10
    "b3GetNumJoints",  # 11
)
_ANCHOR = "b3ConnectPhysicsDirect"  # exported: its runtime address gives the library's load base
_CLIENT_TABLE = "sPhysicsClients1"
_SENSOR_DOUBLES = 9  # struct b3JointSensorState: position, velocity, reaction force[6], motor torque

_LLVM = {types.int64: ir.IntType(64), types.int32: ir.IntType(32), types.float64: ir.DoubleType()}


def _c_function(restype: types.Type, *argtypes: types.Type):  # noqa: ANN202
    """A numba intrinsic `call(address, *args)` calling the C function at a runtime address.

    The address is data, not a compiled-in constant, so the kernels are cached across processes.
    Pointers travel as int64 (the x86-64 and AArch64 ABIs pass both in the same registers)."""

    def codegen(context, builder, signature, args):  # noqa: ANN001, ANN202
        fnty = ir.FunctionType(_LLVM[restype], [_LLVM[t] for t in argtypes])
        address = context.cast(builder, args[0], signature.args[0], types.int64)
        fn = builder.inttoptr(address, fnty.as_pointer())
        values = [context.cast(builder, v, ty, t) for v, ty, t in zip(args[1:], signature.args[1:], argtypes, strict=True)]
        return builder.call(fn, values)

    def call1(typingctx, address, a):  # noqa: ANN001, ANN202
        return restype(address, a), codegen

    def call2(typingctx, address, a, b):  # noqa: ANN001, ANN202
        return restype(address, a, b), codegen

    def call3(typingctx, address, a, b, c):  # noqa: ANN001, ANN202
        return restype(address, a, b, c), codegen

    def call4(typingctx, address, a, b, c, d):  # noqa: ANN001, ANN202
        return restype(address, a, b, c, d), codegen

    return intrinsic((call1, call2, call3, call4)[len(argtypes) - 1])


_I64, _I32, _F64 = types.int64, types.int32, types.float64
_handle_of = _c_function(_I64, _I64)  # b3InitStepSimulationCommand(client)
_submit = _c_function(_I64, _I64, _I64)  # (client, command) -> status
_int_of = _c_function(_I32, _I64)  # b3GetStatusType(status)
_int_of_handle_int = _c_function(_I32, _I64, _I32)  # b3GetNumJoints(client, body)
_control_init = _c_function(_I64, _I64, _I32, _I32)  # (client, body, mode) -> command
_set_dof = _c_function(_I32, _I64, _I32, _F64)  # b3JointControlSet*(command, index, value)
_state_init = _c_function(_I64, _I64, _I32)  # (client, body) -> command
_joint_state = _c_function(_I32, _I64, _I64, _I32, _I64)  # (client, status, joint, *state)


# The kernels' packed arguments (each argument of a compiled call costs a fraction of a us):
#   ints (int64): the client handle, the body, the control mode, substeps, the number n of joints
#     read (the joint vector);
#   indices (int32, (4, m)): each driven joint's q index, u index, joint index and the entry of the
#     targets it takes (itself for the n joints of the joint vector, its master for a coupled one);
#   gains (float64, (4, m)): each driven joint's kp, kd, maximum force and the multiplier of that
#     target (1: exact, so a hand without coupled joints gets its targets as they are).
@njit(cache=True)
def control_kernel(fn, ints, indices, gains, targets, target_velocities):  # noqa: ANN001, ANN201
    """pybullet's setJointMotorControlArray (POSITION_CONTROL) then `substeps` stepSimulation.
    Returns 0, or the status type that was not the expected one."""
    client = ints[0]
    command = _control_init(fn[2], client, ints[1], ints[2])
    for i in range(indices.shape[1]):
        source, ratio = indices[3, i], gains[3, i]
        _set_dof(fn[3], command, indices[0, i], targets[source] * ratio)
        _set_dof(fn[4], command, indices[1, i], gains[0, i])
        _set_dof(fn[5], command, indices[1, i], target_velocities[source] * ratio)
        _set_dof(fn[6], command, indices[1, i], gains[1, i])
        _set_dof(fn[7], command, indices[1, i], gains[2, i])
    status = _int_of(fn[1], _submit(fn[0], client, command))
    if status != _DESIRED_STATE_RECEIVED_COMPLETED:
        return status
    for _ in range(ints[3]):
        status = _int_of(fn[1], _submit(fn[0], client, _handle_of(fn[8], client)))
        if status != _STEP_FORWARD_SIMULATION_COMPLETED:
            return status
    return 0


@njit(cache=True)
def read_kernel(fn, ints, indices, sensor, out, offset):  # noqa: ANN001, ANN201
    """pybullet's getJointStates: angles into out[offset:offset+n], velocities into the next n.
    Returns 0, or the failing status type (-1 where a joint could not be read)."""
    client = ints[0]
    status_handle = _submit(fn[0], client, _state_init(fn[9], client, ints[1]))
    status = _int_of(fn[1], status_handle)
    if status != _ACTUAL_STATE_UPDATE_COMPLETED:
        return status
    n = ints[4]
    address = sensor.ctypes.data
    for i in range(n):
        if _joint_state(fn[10], client, status_handle, indices[2, i], address) == 0:
            return -1
        out[offset + i] = sensor[0]
        out[offset + n + i] = sensor[1]
    return 0


@njit(cache=True)
def _num_joints(fn, client, body):  # noqa: ANN001, ANN202
    return _int_of_handle_int(fn[11], client, body)


@dataclass(frozen=True)
class _Library:
    functions: np.ndarray  # int64 addresses, in _FUNCTIONS order
    client_table: int  # address of pybullet's sPhysicsClients1
    table_size: int  # its number of slots


def _symbol_values(path: str, names: tuple[str, ...]) -> dict[str, tuple[int, int]]:
    """(value, size) of each named symbol in an ELF file's .symtab, read with pyelftools for the
    file's structure and numpy for the scan (pyelftools' own symbol lookup takes 0.6 s here)."""
    from elftools.elf.elffile import ELFFile

    with open(path, "rb") as f:
        elf = ELFFile(f)
        table = elf.get_section_by_name(".symtab")
        if table is None:
            return {}
        strings = elf.get_section(table["sh_link"]).data()
        f.seek(table["sh_offset"])
        raw = f.read(table["sh_size"])
    if table["sh_entsize"] != 24 or elf.elfclass != 64 or not elf.little_endian:
        return {}
    entries = np.frombuffer(raw, dtype=np.dtype([("name", "<u4"), ("info", "u1"), ("other", "u1"),
                                                 ("shndx", "<u2"), ("value", "<u8"), ("size", "<u8")]))
    found = {}
    for name in names:
        at = strings.find(b"\0" + name.encode() + b"\0")
        if at < 0:
            continue
        hit = np.flatnonzero(entries["name"] == at + 1)
        if hit.size and np.all(entries["value"][hit] == entries["value"][hit[0]]):  # one symbol, or none
            found[name] = (int(entries["value"][hit[0]]), int(entries["size"][hit[0]]))
    return found


@functools.cache
def _library() -> _Library | str:
    """The library's addresses, or why the C path is not available."""
    if os.environ.get("SILA_PYBULLET_CAPI", "1") == "0":
        return "SILA_PYBULLET_CAPI=0 is set"
    path = p.__file__
    try:
        lib = ctypes.CDLL(path)
        addresses = np.array([ctypes.cast(getattr(lib, n), ctypes.c_void_p).value for n in _FUNCTIONS], np.int64)
        anchor = ctypes.cast(getattr(lib, _ANCHOR), ctypes.c_void_p).value
    except (OSError, AttributeError) as e:
        return f"pybullet's C API is not exported by {path}: {e}"
    try:
        symbols = _symbol_values(path, (_ANCHOR, _CLIENT_TABLE))
    except ImportError:
        return "pyelftools is not installed"
    except Exception as e:  # noqa: BLE001 - any unreadable file means: use the Python path
        return f"cannot read the symbol table of {path}: {e}"
    if _ANCHOR not in symbols or _CLIENT_TABLE not in symbols:
        return f"{path} has no symbol table entry for {_CLIENT_TABLE}"
    base = anchor - symbols[_ANCHOR][0]
    table, size = symbols[_CLIENT_TABLE]
    return _Library(addresses, base + table, size // ctypes.sizeof(ctypes.c_void_p))


def unavailable_reason() -> str | None:
    """None where the C path works in this process, else why HandSim uses pybullet's Python calls."""
    lib = _library()
    return lib if isinstance(lib, str) else None


class CControl:
    """The compiled control step of one body in one connected PyBullet client."""

    def __init__(self, lib: _Library, handle: int, body: int, joints: list[int], q_index: list[int],
                 u_index: list[int], kp: float, kd: float, max_force: float, substeps: int,
                 followers: tuple[tuple[int, int, float], ...] = (), f_q_index: list[int] | None = None,
                 f_u_index: list[int] | None = None) -> None:
        n, m = len(joints), len(joints) + len(followers)
        self.fn = lib.functions
        self.ints = np.array([handle, body, p.POSITION_CONTROL, substeps, n], dtype=np.int64)
        self.indices = np.array([q_index + list(f_q_index or []), u_index + list(f_u_index or []),
                                 joints + [f[0] for f in followers], list(range(n)) + [f[1] for f in followers]],
                                dtype=np.int32)
        self.gains = np.array([[float(kp)] * m, [float(kd)] * m, [float(max_force)] * m,
                               [1.0] * n + [float(f[2]) for f in followers]])
        self.zeros = np.zeros(n)  # the target velocities when none are given
        self.sensor = np.zeros(_SENSOR_DOUBLES)

    @classmethod
    def bind(cls, client: int, body: int, joints: list[int], kp: float, kd: float, max_force: float,
             substeps: int, followers: tuple[tuple[int, int, float], ...] = ()) -> CControl | None:
        """The C path for `body`'s `joints` in pybullet client `client`, or None where unavailable.
        `followers`: coupled joints (joint index, master's entry in `joints`, multiplier), driven to
        the multiplier times their master's target."""
        lib = _library()
        if isinstance(lib, str) or not 0 <= client < lib.table_size:
            return None
        handle = ctypes.c_void_p.from_address(lib.client_table + client * ctypes.sizeof(ctypes.c_void_p)).value
        # The handle must be this client's: it answers with the body's joint count.
        count = p.getNumJoints(body, physicsClientId=client)
        if not handle or count == 0 or _num_joints(lib.functions, handle, body) != count:
            return None
        infos = [p.getJointInfo(body, j, physicsClientId=client) for j in joints]
        f_infos = [p.getJointInfo(body, f[0], physicsClientId=client) for f in followers]
        bound = cls(lib, handle, body, joints, [i[3] for i in infos], [i[4] for i in infos], kp, kd, max_force, substeps,
                    followers, [i[3] for i in f_infos], [i[4] for i in f_infos])
        # A read changes nothing in the simulation; it checks this build's status codes.
        if read_kernel(bound.fn, bound.ints, bound.indices, bound.sensor, np.zeros(2 * len(joints)), 0) != 0:
            return None
        return bound

    def step(self, targets: np.ndarray, target_velocities: np.ndarray | None = None) -> None:
        """Hold PD targets (within the joint limits) for `substeps` physics steps."""
        tvel = self.zeros if target_velocities is None else np.asarray(target_velocities, dtype=np.float64)
        check_status(control_kernel(self.fn, self.ints, self.indices, self.gains, targets, tvel))

    def read_into(self, out: np.ndarray, offset: int = 0) -> None:
        """Joint angles into out[offset:offset + n], velocities into the next n."""
        check_status(read_kernel(self.fn, self.ints, self.indices, self.sensor, out, offset))


def check_status(status: int) -> None:
    """Raise where a kernel reported that PyBullet did not answer a command as expected."""
    if status:
        raise RuntimeError(f"PyBullet's C API answered status {status} where the command should have completed "
                           "(SILA_PYBULLET_CAPI=0 makes pybullet's Python functions do the calls)")
