"""The exceptions of the package."""


class GridscanError(Exception):
    """Anything the package refuses or that failed; the message names the thing and the problem."""


class GspError(GridscanError, ValueError):
    """A .gsp file or wire message that is not valid (docs/formats.md)."""


class ProtocolError(GridscanError):
    """gridscand answered {"error": {"code", "message"}} (docs/protocol.md, "Errors")."""

    def __init__(self, code, message):
        super().__init__(f"{message} [{code}]")
        self.code = code
        self.message = message


class ScanError(GridscanError):
    """The scan's stream reported an error event that ended it (code device_error) or failed a
    view (view_error)."""

    def __init__(self, event):
        super().__init__(f"scan {event.get('scan_id')}: {event.get('message')} "
                         f"[{event.get('code')}]")
        self.code = event.get("code")
        self.message = event.get("message")
        self.event = event
