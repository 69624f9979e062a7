#!/usr/bin/python3
"""A minimal Modbus gimbal written with pymodbus (Debian python3-pymodbus), independent of rotrax.

Serves the default register map on 127.0.0.1 (a free port, printed as "port N"): a write of the
command block (0..3+4n) is logged as one JSON line with the int32 values decoded by pymodbus'
BinaryPayloadDecoder, the statusword / echo / mode display follow the controlword, and the
feedback block reports the targets as reached. Stops on SIGTERM.
"""
import argparse
import asyncio
import json
import signal
import sys

from pymodbus.constants import Endian
from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.payload import BinaryPayloadDecoder
from pymodbus.server.async_io import ModbusTcpServer

ENABLE, HOLD, DISABLE, FAULT_RESET = 1, 2, 0, 0x80
STATUS = {ENABLE: 0x03, HOLD: 0x05, DISABLE: 0x00, FAULT_RESET: 0x00}


class Gimbal(ModbusSequentialDataBlock):
    def __init__(self, axes, wordorder, log):
        super().__init__(0, [0] * 256)
        self.axes, self.wordorder, self.log = axes, wordorder, log

    def int32s(self, regs):
        d = BinaryPayloadDecoder.fromRegisters(regs, byteorder=Endian.Big, wordorder=self.wordorder)
        return [d.decode_32bit_int() for _ in range(len(regs) // 2)]

    def setValues(self, address, values):
        super().setValues(address, values)
        end = 4 + 4 * self.axes
        if address >= end or address + len(values) <= 0:
            return
        block = super().getValues(0, end)
        cw, mode, seq, watchdog = block[0:4]
        words = self.int32s(block[4:end])
        entry = {"cw": cw, "mode": mode, "seq": seq, "watchdog": watchdog,
                 "pos": words[0::2], "vel": words[1::2]}
        self.log.write(json.dumps(entry) + "\n")
        self.log.flush()
        status = STATUS.get(cw, 0)
        # feedback: 100 status, 101 mode, 102 echo, 103 error, 104.. position/velocity as commanded
        fb = [status, mode, seq, 0] + list(block[4:end]) + [0]
        super().setValues(100, fb)


async def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--log", required=True)
    ap.add_argument("--axes", type=int, default=3)
    ap.add_argument("--word-order", choices=["high", "low"], default="high")
    args = ap.parse_args()
    wordorder = Endian.Big if args.word_order == "high" else Endian.Little
    with open(args.log, "w", encoding="utf-8") as log:
        block = Gimbal(args.axes, wordorder, log)
        slave = ModbusSlaveContext(hr=block, ir=block, zero_mode=True)
        server = ModbusTcpServer(ModbusServerContext(slaves=slave, single=True), address=("127.0.0.1", 0))
        task = asyncio.create_task(server.serve_forever())
        await server.serving
        print("port", server.server.sockets[0].getsockname()[1], flush=True)
        stop = asyncio.Event()
        asyncio.get_running_loop().add_signal_handler(signal.SIGTERM, stop.set)
        await stop.wait()
        task.cancel()
    return 0


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
