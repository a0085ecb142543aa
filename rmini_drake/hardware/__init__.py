"""The r_mini hardware path: serial wire protocol, emulated arm, and the LCM <-> serial driver.

Modelled on Drake's iiwa and Panda drivers: a separate driver process (`rmini driver`)
speaks LCM (`lcmt_panda_command` / `lcmt_panda_status`) to the Drake diagram and the framed,
checksummed protocol of `hardware/PROTOCOL.md` to the arm's microcontroller.
"""
