#!/usr/bin/env python3
"""Writes dbc/*.dbc, the merged dbc/merged/adins.dbc and the label map in docs/wire.md from the
word table below.

The DBC files are the source of truth that adins and cantools load; this script exists so
the four files stay consistent with each other (one layout rule, one label map, one node list).
Edit the tables here and rerun (`python3 dbc/generate.py`), or edit a DBC by hand and this table
with it.

The merged file holds every frame of the four, for tools that take one database (`cantools
decode`, SavvyCAN); it lives in its own folder so that loading every `dbc/*.dbc` (adins'
default) does not see each message twice.

Layout rule (documented in docs/wire.md): an 8-byte classic frame carries two ARINC 429 words,
word A in bytes 0-3 and word B in bytes 4-7, each little-endian with ARINC bit n at frame bit
32*k + n - 1 (Intel order). A 4-byte frame carries one word.
"""
import os
import sys

# ----------------------------------------------------------------------------------------
# Word kinds.
#   bnr(label, name, range, sig, unit, comment, sdi=1)
#   dis(label, name, fields, comment)  fields: (name, arinc_lo_bit, width, factor, unit, table)
# ----------------------------------------------------------------------------------------

STD = "standard"
PRIV = "private"


def bnr(label, name, rng, sig, unit, comment, src=STD, sdi=True):
    return dict(kind="BNR", label=label, name=name, range=rng, sig=sig, unit=unit,
                comment=comment, src=src, sdi=sdi and sig <= 18)


def dis(label, name, fields, comment):
    return dict(kind="DIS", label=label, name=name, fields=fields, comment=comment, src=PRIV,
                sdi=True)


FT_STD = ("ARINC 429 Part 1 Att. 2, as tabulated in the Honeywell EGPWS installation manual "
          "060-4314-150 (see docs/wire.md, Label map)")
FT_704 = ("ARINC 429 Part 1 Att. 2, IRS equipment (ARINC 704); range and bits as commonly "
          "published, not verified against the primary document here")
FT_VANE = ("ARINC 429 label 221; range and bits as commonly published, not verified against the "
           "primary document here")
FT_20 = ("20 significant bits run into the SDI bits 9-10 (ARINC 429 20-bit BNR practice, "
         "e.g. GNSS latitude 110 / IRS present position 310-311); no SDI for this word")

ins_mode = {0: "OFF", 1: "ALIGN", 2: "NAV", 3: "ATT", 4: "FAULT"}
gw_mode = {0: "INIT", 1: "ALIGN", 2: "NAV_COARSE", 3: "NAV_FINE", 4: "NO_AIR_DATA", 5: "FAULT"}

RESET_LSB_NOTE = "LSB under 1 % of the typical 1-sigma of this reset (see docs/wire.md)."

# Frames: (name, id, transmitter, [words], comment)
FRAMES = {
    "gateway": [
        ("GW_RST_DVE", 0x080, "GW", [
            bnr(0o040, "DVE", 64.0, 18, "m/s", "East velocity reset dV_E, subtracted by the INS. " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number of the set this component belongs to")],
         "Platform reset: dV_E"),
        ("GW_RST_DVN", 0x081, "GW", [
            bnr(0o041, "DVN", 64.0, 18, "m/s", "North velocity reset dV_N. " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: dV_N"),
        ("GW_RST_DVU", 0x082, "GW", [
            bnr(0o042, "DVU", 64.0, 18, "m/s", "Up velocity reset dV_U. " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: dV_U"),
        ("GW_RST_PHIE", 0x083, "GW", [
            bnr(0o043, "PHIE", 0.0625, 18, "rad", "Platform tilt reset phi_E (about east). " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: phi_E"),
        ("GW_RST_PHIN", 0x084, "GW", [
            bnr(0o044, "PHIN", 0.0625, 18, "rad", "Platform tilt reset phi_N (about north). " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: phi_N"),
        ("GW_RST_PHIU", 0x085, "GW", [
            bnr(0o045, "PHIU", 0.0625, 18, "rad", "Platform azimuth reset phi_U (about up). " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: phi_U"),
        ("GW_RST_DLAT", 0x086, "GW", [
            bnr(0o046, "DLAT", 0.015625, 18, "rad", "Latitude reset dlat. " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: dlat"),
        ("GW_RST_DLON", 0x087, "GW", [
            bnr(0o047, "DLON", 0.015625, 18, "rad", "Longitude reset dlon (covers 10 km up to 80 deg latitude). " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: dlon"),
        ("GW_RST_DH", 0x088, "GW", [
            bnr(0o050, "DH", 8192.0, 18, "m", "Altitude reset dh. " + RESET_LSB_NOTE, PRIV),
            dis(0o057, "SEQ", [("SEQ", 11, 16, 1, "", None)], "Reset sequence number")],
         "Platform reset: dh"),
        ("GW_GYRO_XY", 0x090, "GW", [
            bnr(0o051, "GYROX", 16.0, 18, "deg/h", "Gyro drift compensation x (absolute, not incremental)", PRIV),
            bnr(0o052, "GYROY", 16.0, 18, "deg/h", "Gyro drift compensation y (absolute)", PRIV)],
         "Gyro drift compensation x/y"),
        ("GW_GYRO_Z", 0x091, "GW", [
            bnr(0o053, "GYROZ", 16.0, 18, "deg/h", "Gyro drift compensation z (absolute)", PRIV)],
         "Gyro drift compensation z"),
        ("GW_NAV_LAT", 0x300, "GW", [
            bnr(0o310, "LAT", 180.0, 20, "deg", "Corrected latitude, coarse. " + FT_20),
            bnr(0o120, "LATF", 180.0 / 2**20, 18, "deg", "Fine residual: latitude = LAT + LATF", PRIV)],
         "Corrected navigation: latitude (two-word split)"),
        ("GW_NAV_LON", 0x301, "GW", [
            bnr(0o311, "LON", 180.0, 20, "deg", "Corrected longitude, coarse. " + FT_20),
            bnr(0o121, "LONF", 180.0 / 2**20, 18, "deg", "Fine residual: longitude = LON + LONF", PRIV)],
         "Corrected navigation: longitude (two-word split)"),
        ("GW_NAV_ALT", 0x302, "GW", [
            bnr(0o054, "ALT", 32768.0, 18, "m", "Stabilised (baro-inertial) altitude", PRIV),
            bnr(0o055, "VZ", 512.0, 18, "m/s", "Stabilised vertical velocity, up positive", PRIV)],
         "Corrected navigation: stabilised altitude and vertical velocity"),
        ("GW_NAV_VEL", 0x303, "GW", [
            bnr(0o122, "VN", 1024.0, 18, "m/s", "Corrected north velocity", PRIV),
            bnr(0o123, "VE", 1024.0, 18, "m/s", "Corrected east velocity", PRIV)],
         "Corrected navigation: horizontal velocity"),
        ("GW_WIND", 0x304, "GW", [
            bnr(0o315, "WS", 256.0, 8, "kt", "Wind speed. " + FT_704),
            bnr(0o316, "WDIR", 180.0, 8, "deg", "Wind direction (true, from). " + FT_704)],
         "Estimated wind, standard words"),
        ("GW_WIND_EN", 0x305, "GW", [
            bnr(0o056, "WE", 256.0, 18, "m/s", "Wind east component (air mass moving toward east)", PRIV),
            bnr(0o060, "WN", 256.0, 18, "m/s", "Wind north component", PRIV)],
         "Estimated wind, fine components"),
        ("GW_SIGMA", 0x306, "GW", [
            bnr(0o061, "SPOS", 65536.0, 18, "m", "Estimated horizontal position error 1-sigma", PRIV),
            bnr(0o062, "SVEL", 256.0, 18, "m/s", "Estimated horizontal velocity error 1-sigma", PRIV)],
         "Estimated errors (1-sigma)"),
        ("GW_SIGMA_ATT", 0x307, "GW", [
            bnr(0o063, "SATT", 1024.0, 18, "arcmin", "Estimated attitude error 1-sigma (largest axis)", PRIV),
            bnr(0o064, "SALT", 4096.0, 18, "m", "Estimated altitude error 1-sigma", PRIV)],
         "Estimated errors (1-sigma), attitude and altitude"),
        ("GW_STATUS", 0x308, "GW", [
            dis(0o272, "GWST", [("MODE", 11, 3, 1, "", gw_mode), ("ADC_OK", 14, 1, 1, "", None),
                                ("INS_OK", 15, 1, 1, "", None), ("FV_OK", 16, 1, 1, "", None),
                                ("HEARTBEAT", 17, 8, 1, "", None)],
                "Filter status; HEARTBEAT increments per message and wraps at 256"),
            dis(0o273, "GWCNT", [("FUSED", 11, 10, 1, "", None), ("REJECTED", 21, 9, 1, "", None)],
                "Measurement counters, wrapping at 1024 (fused) and 512 (rejected)")],
         "Filter status and heartbeat with counters"),
    ],
    "ins": [
        ("INS_TIME", 0x100, "INS", [
            dis(0o160, "TTC", [("SEC", 11, 19, 1, "s", None)],
                "Time tag, whole seconds since rig start, wraps at 524288 s (6 d 1 h 38 min 8 s)"),
            dis(0o161, "TTF", [("FRAC", 11, 17, 0.00001, "s", None)],
                "Time tag fraction in 10 us steps (0..99999); t = TTC_SEC + TTF_FRAC")],
         "Time tag of this INS cycle's frames (coarse/fine, sampled together)"),
        ("INS_LAT", 0x101, "INS", [
            bnr(0o310, "LAT", 180.0, 20, "deg", "Present position latitude, coarse. " + FT_20),
            bnr(0o120, "LATF", 180.0 / 2**20, 18, "deg", "Fine residual: latitude = LAT + LATF", PRIV)],
         "INS latitude (two-word split)"),
        ("INS_LON", 0x102, "INS", [
            bnr(0o311, "LON", 180.0, 20, "deg", "Present position longitude, coarse. " + FT_20),
            bnr(0o121, "LONF", 180.0 / 2**20, 18, "deg", "Fine residual: longitude = LON + LONF", PRIV)],
         "INS longitude (two-word split)"),
        ("INS_ALT", 0x103, "INS", [
            bnr(0o361, "HI", 131072.0, 17, "ft", "Inertial altitude. " + FT_704),
            bnr(0o365, "VZ", 32768.0, 15, "ft/min", "Inertial vertical velocity, up positive. " + FT_704)],
         "INS inertial altitude and vertical velocity"),
        ("INS_VN", 0x104, "INS", [
            bnr(0o366, "VNS", 4096.0, 15, "kt", "N-S velocity, north positive. " + FT_704),
            bnr(0o122, "VNF", 1024.0, 18, "m/s", "North velocity, fine", PRIV)],
         "INS north velocity"),
        ("INS_VE", 0x105, "INS", [
            bnr(0o367, "VEW", 4096.0, 15, "kt", "E-W velocity, east positive. " + FT_704),
            bnr(0o123, "VEF", 1024.0, 18, "m/s", "East velocity, fine", PRIV)],
         "INS east velocity"),
        ("INS_ATT", 0x106, "INS", [
            bnr(0o324, "PITCH", 180.0, 14, "deg", "Pitch angle, nose up positive. " + FT_STD),
            bnr(0o325, "ROLL", 180.0, 14, "deg", "Roll angle, right wing down positive. " + FT_STD)],
         "INS pitch and roll, standard"),
        ("INS_ATT_FINE", 0x107, "INS", [
            bnr(0o124, "PITCHF", 180.0, 18, "deg", "Pitch angle, fine", PRIV),
            bnr(0o125, "ROLLF", 180.0, 18, "deg", "Roll angle, fine", PRIV)],
         "INS pitch and roll, fine"),
        ("INS_HDG", 0x108, "INS", [
            bnr(0o314, "HDG", 180.0, 15, "deg", "True (platform) heading. " + FT_STD),
            bnr(0o126, "HDGF", 180.0, 18, "deg", "True (platform) heading, fine", PRIV)],
         "INS platform heading"),
        ("INS_RATE_PQ", 0x109, "INS", [
            bnr(0o326, "P", 128.0, 13, "deg/s", "Body pitch rate, nose up positive. " + FT_704),
            bnr(0o327, "Q", 128.0, 13, "deg/s", "Body roll rate, right wing down positive. " + FT_704)],
         "Body rates, pitch and roll axes"),
        ("INS_RATE_R", 0x10A, "INS", [
            bnr(0o330, "R", 128.0, 13, "deg/s", "Body yaw rate, nose right positive. " + FT_704)],
         "Body rate, yaw axis"),
        ("INS_ACC_XY", 0x10B, "INS", [
            bnr(0o331, "AX", 4.0, 12, "g", "Body longitudinal acceleration, forward positive. " + FT_STD),
            bnr(0o332, "AY", 4.0, 12, "g", "Body lateral acceleration, right positive. " + FT_704)],
         "Body accelerations x/y, standard (saturate at 4 g)"),
        ("INS_ACC_Z", 0x10C, "INS", [
            bnr(0o333, "AZ", 4.0, 12, "g", "Body normal acceleration, up positive. " + FT_704),
            bnr(0o127, "AXW", 128.0, 18, "m/s2", "Body x specific force, wide range (fighter: 8 g)", PRIV)],
         "Body acceleration z, standard; x wide"),
        ("INS_ACC_WIDE", 0x10D, "INS", [
            bnr(0o130, "AYW", 128.0, 18, "m/s2", "Body y specific force, wide range", PRIV),
            bnr(0o131, "AZW", 128.0, 18, "m/s2", "Body z specific force, wide range", PRIV)],
         "Body specific force y/z, wide range"),
        ("INS_VZ", 0x10F, "INS", [
            bnr(0o135, "VZF", 512.0, 18, "m/s", "Inertial vertical velocity, fine, up positive (365 saturates at 166 m/s, a fighter's dive exceeds it)", PRIV)],
         "INS vertical velocity, fine"),
        ("INS_STATUS", 0x10E, "INS", [
            dis(0o270, "INSST", [("MODE", 11, 3, 1, "", ins_mode), ("VALID", 14, 1, 1, "", None),
                                 ("RST_PEND", 15, 1, 1, "", None), ("RST_COUNT", 16, 8, 1, "", None)],
                "INS status; RST_COUNT counts applied reset sets, wrapping at 256"),
            dis(0o271, "ACK", [("SEQ", 11, 16, 1, "", None)],
                "Acknowledgement: sequence number of the last reset set applied")],
         "INS status and reset acknowledgement"),
    ],
    "adc": [
        ("ADC_TIME", 0x204, "ADC", [
            dis(0o160, "TTC", [("SEC", 11, 19, 1, "s", None)],
                "Time tag, whole seconds since rig start, wraps at 524288 s"),
            dis(0o161, "TTF", [("FRAC", 11, 17, 0.00001, "s", None)],
                "Time tag fraction in 10 us steps (0..99999); t = TTC_SEC + TTF_FRAC")],
         "Time tag of this air-data sample, sent first (rigs running faster than real time)"),
        ("ADC_ALT", 0x200, "ADC", [
            bnr(0o203, "PALT", 131072.0, 17, "ft", "Pressure altitude. " + FT_STD),
            bnr(0o212, "HDOT", 32768.0, 11, "ft/min", "Altitude rate. " + FT_STD)],
         "Pressure altitude and altitude rate"),
        ("ADC_TAS", 0x201, "ADC", [
            bnr(0o210, "TAS", 2048.0, 15, "kt", "True airspeed. " + FT_STD),
            bnr(0o132, "TASF", 1024.0, 18, "m/s", "True airspeed, fine", PRIV)],
         "True airspeed"),
        ("ADC_CAS", 0x202, "ADC", [
            bnr(0o206, "CAS", 1024.0, 14, "kt", "Computed airspeed. " + FT_STD),
            bnr(0o205, "MACH", 4.096, 16, "", "Mach number. " + FT_704)],
         "Computed airspeed and Mach"),
        ("ADC_SAT", 0x203, "ADC", [
            bnr(0o213, "SAT", 512.0, 11, "degC", "Static air temperature. " + FT_STD),
            bnr(0o133, "HDOTF", 512.0, 18, "m/s", "Altitude rate, fine, up positive", PRIV)],
         "Static air temperature; fine altitude rate"),
        ("ADC_VANES", 0x205, "ADC", [
            bnr(0o221, "AOA", 180.0, 12, "deg", "Indicated angle of attack (average), nose above the air velocity positive. " + FT_VANE),
            bnr(0o141, "AOAF", 180.0 / 2**12, 18, "deg", "Fine residual: angle of attack = AOA + AOAF", PRIV)],
         "Angle-of-attack vanes (not mapped by the shipped configurations; map adc.fields.alpha to use them)"),
        ("ADC_SIDESLIP", 0x206, "ADC", [
            bnr(0o142, "SSA", 180.0, 18, "deg", "Sideslip angle, air velocity to the right of the nose positive", PRIV)],
         "Sideslip vane (not mapped by the shipped configurations; map adc.fields.beta to use it)"),
    ],
    "flux_valve": [
        ("FV_TIME", 0x281, "FV", [
            dis(0o160, "TTC", [("SEC", 11, 19, 1, "s", None)],
                "Time tag, whole seconds since rig start, wraps at 524288 s"),
            dis(0o161, "TTF", [("FRAC", 11, 17, 0.00001, "s", None)],
                "Time tag fraction in 10 us steps (0..99999); t = TTC_SEC + TTF_FRAC")],
         "Time tag of this flux-valve sample, sent first"),
        ("FV_HDG", 0x280, "FV", [
            bnr(0o320, "MHDG", 180.0, 15, "deg", "Magnetic heading. " + FT_STD),
            bnr(0o134, "MHDGF", 180.0, 18, "deg", "Magnetic heading, fine", PRIV)],
         "Flux valve magnetic heading"),
    ],
}

# The standard-label profile (config/standard-429.toml): an IRS, an air data computer and a flux
# valve as real equipment behind an ARINC 429 -> CAN bridge sends them: standard labels only, at
# their standard range and resolution, no time tags, no reset acknowledgement; one word per
# 4-byte frame or two per 8-byte frame as in the main catalog. Transmit periods (ms) are the
# profile's choice within the rates commonly published for ARINC 704 IRS and ARINC 706 ADC
# outputs: position 10 Hz, velocity and altitude 25 Hz, attitude, heading, body rates and
# accelerations 50 Hz; air data 20 Hz; magnetic heading 10 Hz.
STANDARD = {
    "irs": [
        ("IRS_POS", 0x180, "INS", [
            bnr(0o310, "LAT", 180.0, 20, "deg", "Present position latitude. " + FT_20),
            bnr(0o311, "LON", 180.0, 20, "deg", "Present position longitude. " + FT_20)],
         "IRS present position", 100),
        ("IRS_ALT", 0x181, "INS", [
            bnr(0o361, "HI", 131072.0, 17, "ft", "Inertial altitude. " + FT_704),
            bnr(0o365, "VZ", 32768.0, 15, "ft/min", "Inertial vertical velocity, up positive. " + FT_704)],
         "IRS inertial altitude and vertical velocity", 40),
        ("IRS_VEL", 0x182, "INS", [
            bnr(0o366, "VNS", 4096.0, 15, "kt", "N-S velocity, north positive. " + FT_704),
            bnr(0o367, "VEW", 4096.0, 15, "kt", "E-W velocity, east positive. " + FT_704)],
         "IRS north and east velocity", 40),
        ("IRS_ATT", 0x183, "INS", [
            bnr(0o324, "PITCH", 180.0, 14, "deg", "Pitch angle, nose up positive. " + FT_STD),
            bnr(0o325, "ROLL", 180.0, 14, "deg", "Roll angle, right wing down positive. " + FT_STD)],
         "IRS pitch and roll", 20),
        ("IRS_HDG", 0x184, "INS", [
            bnr(0o314, "HDG", 180.0, 15, "deg", "True heading. " + FT_STD)],
         "IRS true heading", 20),
        ("IRS_RATE_PQ", 0x185, "INS", [
            bnr(0o326, "P", 128.0, 13, "deg/s", "Body pitch rate, nose up positive. " + FT_704),
            bnr(0o327, "Q", 128.0, 13, "deg/s", "Body roll rate, right wing down positive. " + FT_704)],
         "IRS body rates, pitch and roll axes", 20),
        ("IRS_RATE_R", 0x186, "INS", [
            bnr(0o330, "R", 128.0, 13, "deg/s", "Body yaw rate, nose right positive. " + FT_704)],
         "IRS body rate, yaw axis", 20),
        ("IRS_ACC_XY", 0x187, "INS", [
            bnr(0o331, "AX", 4.0, 12, "g", "Body longitudinal acceleration, forward positive. " + FT_STD),
            bnr(0o332, "AY", 4.0, 12, "g", "Body lateral acceleration, right positive. " + FT_704)],
         "IRS body accelerations x/y", 20),
        ("IRS_ACC_Z", 0x188, "INS", [
            bnr(0o333, "AZ", 4.0, 12, "g", "Body normal acceleration, up positive. " + FT_704)],
         "IRS body normal acceleration; the last frame of each 50 Hz cycle", 20),
    ],
    "adc": [
        ("ADC_ALT", 0x220, "ADC", [
            bnr(0o203, "PALT", 131072.0, 17, "ft", "Pressure altitude. " + FT_STD),
            bnr(0o212, "HDOT", 32768.0, 11, "ft/min", "Altitude rate. " + FT_STD)],
         "Pressure altitude and altitude rate", 50),
        ("ADC_TAS", 0x221, "ADC", [
            bnr(0o210, "TAS", 2048.0, 15, "kt", "True airspeed. " + FT_STD),
            bnr(0o206, "CAS", 1024.0, 14, "kt", "Computed airspeed. " + FT_STD)],
         "True and computed airspeed", 50),
        ("ADC_MACH", 0x222, "ADC", [
            bnr(0o205, "MACH", 4.096, 16, "", "Mach number. " + FT_704),
            bnr(0o213, "SAT", 512.0, 11, "degC", "Static air temperature. " + FT_STD)],
         "Mach and static air temperature", 50),
    ],
    "flux_valve": [
        ("FV_HDG", 0x290, "FV", [
            bnr(0o320, "MHDG", 180.0, 15, "deg", "Magnetic heading. " + FT_STD)],
         "Flux valve magnetic heading", 100),
    ],
}

STANDARD_COMMENT = {
    "irs": "Standard-label profile: IRS frames (ARINC 704 labels, no time tag, no reset acknowledgement).",
    "adc": "Standard-label profile: air data computer frames (standard labels, no time tag).",
    "flux_valve": "Standard-label profile: flux valve frames (standard label 320, no time tag).",
}

SSM_BNR = {0: "FW", 1: "NCD", 2: "FT", 3: "NO"}
SSM_DIS = {0: "NO", 1: "NCD", 2: "FT", 3: "FW"}
SDI = {0: "ALL", 1: "SYS1", 2: "SYS2", 3: "SYS3"}

FILE_COMMENT = {
    "adc": "Air data computer frames.",
    "ins": "Platform INS / IMU frames.",
    "flux_valve": "Flux valve (magnetic heading) frames.",
    "gateway": "Gateway outputs: platform reset commands, gyro compensation, corrected navigation, wind, sigma, status.",
}

MERGED_COMMENT = ("Every adins frame in one file (INS, air data computer, flux valve, gateway), for "
                  "tools that take a single database; the same frames as dbc/adc.dbc, dbc/ins.dbc, "
                  "dbc/flux_valve.dbc and dbc/gateway.dbc.")

COMMON = ("Each ARINC 429 word sits little-endian in 4 bytes (word A bytes 0-3, word B bytes 4-7), "
          "ARINC bit n at frame bit 32k+n-1. The label octet is sent MSB first, so the LABEL signal "
          "holds the octal label bit-reversed (203 -> raw 193); its value table names the octal label. "
          "PAR is odd parity over the 32 bits. Standard labels keep their standard range and "
          "significant bits (source in each label comment). Private labels (040-064, 120-135, "
          "160-161, 270-273) carry what has no standard word; they are chosen among labels this "
          "catalog does not use, and since label meaning depends on the equipment ID they must "
          "be checked against the transmitter's label list on a real bus. "
          "Generated by dbc/generate.py; see docs/wire.md.")


def rev8(v):
    return int(f"{v:08b}"[::-1], 2)


def signals_for(word, k):
    base = 32 * k
    n = word["name"]
    sigs = [(f"{n}_LABEL", base + 0, 8, "+", 1, 0, 0, 255, "", None)]
    if word["sdi"]:
        sigs.append((f"{n}_SDI", base + 8, 2, "+", 1, 0, 0, 3, "", "SDI"))
    if word["kind"] == "BNR":
        sig = word["sig"]
        lsb = word["range"] / 2**sig
        lo = 28 - sig
        sigs.append((f"{n}_DATA", base + lo, sig + 1, "-", lsb, 0, -word["range"],
                     word["range"] - lsb, word["unit"], None))
    else:
        for (fname, arinc_lo, width, factor, unit, table) in word["fields"]:
            mx = (2**width - 1) * factor
            if fname == "FRAC":
                mx = 99999 * factor
            sigs.append((f"{n}_{fname}", base + arinc_lo - 1, width, "+", factor, 0, 0, mx, unit,
                         table))
    sigs.append((f"{n}_SSM", base + 29, 2, "+", 1, 0, 0, 3, "", "SSM"))
    sigs.append((f"{n}_PAR", base + 31, 1, "+", 1, 0, 0, 1, "", None))
    return sigs


def fmt_num(x):
    if isinstance(x, int) or float(x).is_integer():
        return str(int(x))
    return repr(float(x))


# Every file declares the same nodes with the same comments, so that any subset of the files,
# loaded in any order, sees one consistent node list (cantools keeps the last file's list).
NODES = [
    ("ADC", "Air data computer: pressure altitude, airspeeds, Mach, temperature."),
    ("INS", "Platform INS / IMU: position, velocity, attitude, heading, body rates and "
            "specific force; applies the gateway's resets and acknowledges them."),
    ("FV", "Flux valve: magnetic heading."),
    ("GW", "The adins gateway: fuses INS, air data and flux valve; sends platform resets, "
           "gyro compensation, corrected navigation, wind, sigma and status."),
    ("MC", "Mission computer: stands for every consumer of the gateway's navigation outputs "
           "(displays, recorders, autopilot)."),
]

# Nominal transmit periods (ms) per transmitter and frame kind: the rig's and config/gateway.toml's
# defaults (INS 50 Hz, ADC 20 Hz, flux valve 10 Hz, navigation 10 Hz, wind/sigma/status 1 Hz).
# 0 = sent on event (a reset set or a drift compensation when the filter computes one).
def cycle_time_ms(name, tx):
    if tx == "INS":
        return 20
    if tx == "ADC":
        return 50
    if tx == "FV":
        return 100
    if name.startswith(("GW_RST_", "GW_GYRO_")):
        return 0
    if name.startswith("GW_NAV_"):
        return 100
    return 1000


def receivers_of(name, tx):
    """Who reads a frame: the gateway reads the devices; the INS reads resets and drift
    compensation; the navigation outputs go to their consumers."""
    if tx in ("INS", "ADC", "FV"):
        return "GW"
    if name.startswith(("GW_RST_", "GW_GYRO_")):
        return "INS"
    return "MC"


def frame_block(frames, out, cms, vals, attrs, cycles):
    for frame in frames:
        (mname, mid, tx, words, mcomment) = frame[:5]
        period = frame[5] if len(frame) > 5 else cycle_time_ms(mname, tx)
        size = 4 * len(words)
        rx = receivers_of(mname, tx)
        out.append(f"\nBO_ {mid} {mname}: {size} {tx}")
        labels = []
        for k, w in enumerate(words):
            labels.append(f"{w['label']:03o} {w['name']}")
            for (sname, start, size_, sign, factor, offset, mn, mx, unit, table) in signals_for(w, k):
                out.append(f' SG_ {sname} : {start}|{size_}@1{sign} ({fmt_num(factor)},{fmt_num(offset)}) '
                           f'[{fmt_num(mn)}|{fmt_num(mx)}] "{unit}" {rx}')
                if sname.endswith("_LABEL"):
                    vals.append(f'VAL_ {mid} {sname} {rev8(w["label"])} "{w["label"]:03o}" ;')
                    enc = 0 if w["kind"] == "BNR" else 2
                    attrs.append(f'BA_ "ArincEncoding" SG_ {mid} {sname} {enc};')
                    src = "standard label" if w["src"] == STD else "private label"
                    cms.append(f'CM_ SG_ {mid} {sname} "Label {w["label"]:03o} ({src}), {w["kind"]}: {w["comment"]}";')
                elif table == "SSM":
                    t = SSM_BNR if w["kind"] == "BNR" else SSM_DIS
                    vals.append(f"VAL_ {mid} {sname} " + " ".join(f'{a} "{b}"' for a, b in t.items()) + " ;")
                elif table == "SDI":
                    vals.append(f"VAL_ {mid} {sname} " + " ".join(f'{a} "{b}"' for a, b in SDI.items()) + " ;")
                elif isinstance(table, dict):
                    vals.append(f"VAL_ {mid} {sname} " + " ".join(f'{a} "{b}"' for a, b in table.items()) + " ;")
                if sname.endswith("_DATA"):
                    lsb = w["range"] / 2**w["sig"]
                    cms.append(f'CM_ SG_ {mid} {sname} "{w["comment"]} Range +-{fmt_num(w["range"])} {w["unit"]}, '
                               f'{w["sig"]} significant bits, LSB {lsb:.6g} {w["unit"]}.";')
        out.append("")
        cms.append(f'CM_ BO_ {mid} "{mcomment}. Words: {"; ".join(labels)}.";')
        cycles.append(f'BA_ "GenMsgCycleTime" BO_ {mid} {period};')


def write_dbc(path, db_name, comment, groups, table=None):
    """One DBC file holding the frames of `groups` (keys of `table`, FRAMES by default)."""
    table = FRAMES if table is None else table
    out = ['VERSION "adins-wire-1"\n\nNS_ :\n\nBS_:\n']
    out.append("BU_: " + " ".join(n for n, _ in NODES) + "\n")
    cms, vals, attrs, cycles = [], [], [], []
    for key in groups:
        frame_block(table[key], out, cms, vals, attrs, cycles)
    text = "\n".join(out) + "\n"
    text += f'\nCM_ "{comment} {COMMON}";\n'
    text += "\n".join(f'CM_ BU_ {n} "{c}";' for n, c in NODES) + "\n"
    text += "\n".join(cms) + "\n"
    text += '\nBA_DEF_ "BusType" STRING ;\n'
    text += 'BA_DEF_ "DBName" STRING ;\n'
    text += 'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;\n'
    text += 'BA_DEF_ SG_ "ArincEncoding" ENUM "BNR","BCD","DIS";\n'
    text += 'BA_DEF_DEF_ "BusType" "CAN";\n'
    text += 'BA_DEF_DEF_ "DBName" "";\n'
    text += 'BA_DEF_DEF_ "GenMsgCycleTime" 0;\n'
    text += 'BA_DEF_DEF_ "ArincEncoding" "BNR";\n'
    text += 'BA_ "BusType" "CAN";\n'
    text += f'BA_ "DBName" "{db_name}";\n'
    text += "\n".join(cycles + attrs) + "\n\n"
    text += "\n".join(vals) + "\n"
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def label_map(rows):
    lines = ["| label | quantity | kind | range | sig bits | LSB | unit | CAN ID | frame | word |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (key, mname, mid, k, w) in rows:
        if w["kind"] == "BNR":
            lsb = w["range"] / 2**w["sig"]
            lines.append(f"| {w['label']:03o} | {w['comment'].split('.')[0]} | BNR {w['src']} | "
                         f"±{fmt_num(w['range'])} | {w['sig']} | {lsb:.4g} | {w['unit']} | "
                         f"0x{mid:03X} | {mname} | {'AB'[k]} |")
        else:
            fields = ", ".join(f"{f[0]}: bits {f[1]}–{f[1] + f[2] - 1}" for f in w["fields"])
            lines.append(f"| {w['label']:03o} | {w['comment'].split(';')[0]} ({fields}) | discrete {w['src']} | "
                         f"– | – | – | – | 0x{mid:03X} | {mname} | {'AB'[k]} |")
    return "\n".join(lines) + "\n"


def main():
    root = os.path.dirname(os.path.abspath(__file__))
    rows = []
    for key, frames in FRAMES.items():
        write_dbc(os.path.join(root, f"{key}.dbc"), f"adins_{key}", FILE_COMMENT[key], [key])
        for (mname, mid, tx, words, _) in frames:
            for k, w in enumerate(words):
                rows.append((key, mname, mid, k, w))
    write_dbc(os.path.join(root, "merged", "adins.dbc"), "adins", MERGED_COMMENT, list(FRAMES))
    std_rows = []
    for key, frames in STANDARD.items():
        write_dbc(os.path.join(root, "standard-429", f"{key}.dbc"), f"adins_standard_429_{key}",
                  STANDARD_COMMENT[key], [key], STANDARD)
        for frame in frames:
            (mname, mid, tx, words, _) = frame[:5]
            for k, w in enumerate(words):
                std_rows.append((key, mname, mid, k, w))
    rows.sort(key=lambda r: r[2])
    std_rows.sort(key=lambda r: r[2])
    wire_md = os.path.join(root, "..", "docs", "wire.md")
    with open(wire_md) as f:
        doc = f.read()
    for marker, r in (("label-map", rows), ("label-map-standard", std_rows)):
        begin, end = f"<!-- {marker}:begin -->\n", f"<!-- {marker}:end -->"
        head, rest = doc.split(begin, 1)
        _, tail = rest.split(end, 1)
        doc = head + begin + label_map(r) + end + tail
    with open(wire_md, "w") as f:
        f.write(doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
