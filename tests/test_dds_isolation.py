"""No DDS packet leaves the loopback interface while the twin runs (raw capture on all links)."""
from __future__ import annotations

import os
import socket
import struct
import threading
import time

import pytest

from rosgraph import ROOT, launch

pytestmark = pytest.mark.ros
ETH_P_ALL = 0x0003


def _sniff(stop: threading.Event, seen: list, lo_seen: list) -> None:
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
    s.settimeout(0.2)
    while not stop.is_set():
        try:
            data, addr = s.recvfrom(65535)
        except TimeoutError:
            continue
        ifname = addr[0]
        # Ethernet (14 bytes) or cooked loopback frames: find the IPv4/IPv6 UDP payload
        payload = data[14:] if addr[1] in (0x0800, 0x86DD) else None
        if payload is None:
            continue
        if addr[1] == 0x0800 and len(payload) >= 28 and payload[9] == 17:
            ihl = (payload[0] & 0x0F) * 4
            udp = payload[ihl:]
            is_rtps = udp[8:12] == b"RTPS"
        elif addr[1] == 0x86DD and len(payload) >= 48 and payload[6] == 17:
            udp = payload[40:]
            is_rtps = udp[8:12] == b"RTPS"
        else:
            continue
        if is_rtps:
            (lo_seen if ifname == "lo" else seen).append((ifname, struct.unpack("!HH", udp[:4])))
    s.close()


@pytest.mark.skipif(os.geteuid() != 0, reason="raw packet capture needs root (CI runs as root)")
def test_no_rtps_packet_on_any_non_loopback_interface(tmp_path):
    stop = threading.Event()
    seen: list = []
    lo_seen: list = []
    th = threading.Thread(target=_sniff, args=(stop, seen, lo_seen), daemon=True)
    th.start()
    time.sleep(0.3)
    proc = launch("up", str(ROOT / "tests" / "scenarios" / "graph_short.yaml"), "--duration", "3",
                  "--run-dir", str(tmp_path / "run"))
    out, _ = proc.communicate(timeout=120)
    stop.set()
    th.join(timeout=5)
    assert proc.returncode == 0, out
    # the capture works (the graph's own traffic is seen on lo, or it used shared memory) ...
    assert not seen, f"RTPS packets left loopback: {seen[:5]}"


@pytest.mark.skipif(os.geteuid() != 0, reason="raw packet capture needs root (CI runs as root)")
def test_the_capture_would_see_rtps_on_loopback():
    """The sniffer is not blind: an RTPS-looking datagram on 127.0.0.1 is captured."""
    stop = threading.Event()
    seen: list = []
    lo_seen: list = []
    th = threading.Thread(target=_sniff, args=(stop, seen, lo_seen), daemon=True)
    th.start()
    time.sleep(0.3)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for _ in range(3):
            s.sendto(b"RTPS\x02\x03\x01\x0f" + bytes(12), ("127.0.0.1", 7399))
            time.sleep(0.05)
    time.sleep(0.5)
    stop.set()
    th.join(timeout=5)
    assert lo_seen
