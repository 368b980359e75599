"""The operator GUI and the 3D visualisation of the real-time simulator, in the browser.

A gateway process (`gateway.Gateway`) subscribes to the simulator's UDP protocol and
serves the browser pages over HTTP and one WebSocket; operator commands go back as
OPERATOR_COMMAND packets. Nothing here runs in the real-time loop: the gateway only
receives datagrams and sends the odd command, and a slow browser only loses frames.
See docs/gui.md.
"""

GUI_HTTP_PORT = 8470  # default TCP port of the pages
