"""Count what widgets send to the front end: every comm message, sized as the kernel frames and signs it.

Used by benchmarks/model_update.py (bytes per update) and tests/test_widgets.py.
"""

from __future__ import annotations

import json

import comm
import ipycanvas
from comm.base_comm import BaseComm
from jupyter_client.session import Session


class Recorder:
    """Every comm message the widgets send, with its size on the wire (the kernel's session framing)."""

    def __init__(self) -> None:
        self.messages = []  # (comm_id, msg_type, data, buffers)
        self._session = Session(key=b"a-signing-key-as-long-as-a-real-one")

    def publish(self, comm_id, msg_type, data, metadata, buffers) -> None:
        self.messages.append((comm_id, msg_type, data or {}, [bytes(b) for b in (buffers or [])]))

    def clear(self) -> None:
        self.messages.clear()

    def wire_bytes(self, messages=None) -> int:
        """Bytes of the messages as the kernel sends them: signed JSON frames plus the binary buffers."""
        total = 0
        for comm_id, msg_type, data, buffers in self.messages if messages is None else messages:
            msg = self._session.msg(msg_type, content={"comm_id": comm_id, "data": data})
            frames = self._session.serialize(msg)
            total += sum(len(f) for f in frames[1:]) + sum(len(b) for b in buffers)  # frames[0] is the delimiter
        return total

    def to(self, widget) -> list:
        """The messages sent to one widget's model."""
        return [m for m in self.messages if m[0] == widget.model_id]

    def canvas_commands(self) -> list:
        """The ipycanvas draw commands sent, decoded: [(command name, args), ...] in order."""
        names = ipycanvas.canvas._CMD_LIST
        found = []
        manager = ipycanvas.canvas._CANVAS_MANAGER.model_id
        for comm_id, _, _, buffers in self.messages:
            if comm_id != manager or not buffers:
                continue
            commands = json.loads(buffers[0].decode("utf-8"))
            if commands and isinstance(commands[0], int):
                commands = [commands]
            found += [(names[c[0]], c[1] if len(c) > 1 else []) for c in commands]
        return found


def install(monkeypatch) -> Recorder:
    """Record what every widget made from now on sends, and what the shared ipycanvas manager sends.

    ``monkeypatch`` is pytest's fixture (or anything with its ``setattr``), so the patch is undone after.
    """
    recorder = Recorder()

    class RecordingComm(BaseComm):
        def publish_msg(self, msg_type, data=None, metadata=None, buffers=None, **keys):
            recorder.publish(self.comm_id, msg_type, data, metadata, buffers)

    monkeypatch.setattr(comm, "create_comm", lambda *args, **kwargs: RecordingComm(*args, **kwargs))
    manager = ipycanvas.canvas._CANVAS_MANAGER
    monkeypatch.setattr(
        manager.comm,
        "publish_msg",
        lambda msg_type, data=None, metadata=None, buffers=None, **keys: recorder.publish(
            manager.comm.comm_id, msg_type, data, metadata, buffers
        ),
    )
    return recorder
