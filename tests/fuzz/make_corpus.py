#!/usr/bin/env python3
"""Regenerates the seed corpora of tests/fuzz/corpus/ from data/, the shipped configs and the
scenarios: small files (truncated clouds, a handful of lanelets / lane segments) so each stays
well under 100 KB. The DDS seeds come from fuzz_dds_message itself (see tests/fuzz/README.md)."""
import json
import os
import re
import struct
import sys

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(TOP, "tests", "fuzz", "corpus")
SEP = b"\n%%%%\n"


def put(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def read(rel, mode="rb"):
    with open(os.path.join(TOP, rel), mode) as f:
        return f.read()


def lzf_literal(raw):
    """LZF stream of literal runs only (control byte n < 32: n + 1 literal bytes follow)."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def clouds():
    kitti = read("data/kitti_raw/0000000000.bin")
    put("cloud_bin", "kitti_256pts", b"\x00" + kitti[:256 * 16])
    av2 = read("data/av2_7fab2350/315966265259836000.bin")
    put("cloud_bin", "av2_128pts", b"\x00" + av2[:128 * 16])
    put("cloud_bin", "kitti5_100pts", b"\x01" + kitti[:100 * 20])
    put("cloud_bin", "nan_point", b"\x00" + struct.pack("<4f", float("nan"), 1, 2, 3) +
        struct.pack("<4f", 1, 2, 3, 4))
    pts = [struct.unpack("<4f", kitti[i * 16:(i + 1) * 16]) for i in range(64)]
    head = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\n"
            "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {mode}\n")
    put("cloud_pcd", "ascii.pcd", head.format(n=len(pts), mode="ascii") +
        "".join("%g %g %g %g\n" % p for p in pts))
    put("cloud_pcd", "binary.pcd", head.format(n=len(pts), mode="binary").encode() +
        b"".join(struct.pack("<4f", *p) for p in pts))
    soa = b"".join(struct.pack("<%df" % len(pts), *[p[k] for p in pts]) for k in range(4))
    comp = lzf_literal(soa)
    put("cloud_pcd", "binary_compressed.pcd",
        head.format(n=len(pts), mode="binary_compressed").encode() +
        struct.pack("<II", len(comp), len(soa)) + comp)
    put("cloud_pcd", "xyz_double_ascii.pcd",
        "VERSION .7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
        "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n")
    put("cloud_pcd", "organized_u16.pcd",
        "VERSION .7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\n"
        "HEIGHT 2\nPOINTS 4\nDATA ascii\n1 2 3 0\n4 5 6 1\nnan nan nan 2\n7 8 9 3\n")


def grids():
    yaml = ("image: map.pgm\nresolution: 0.2\norigin: [-10.0, -5.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")
    w, h = 8, 6
    pix = bytes([0, 205, 254, 128, 30, 200, 254, 0] * h)
    put("grid_pgm", "trinary_p5", yaml.encode() + SEP + b"P5\n# srq\n%d %d\n255\n" % (w, h) + pix)
    put("grid_pgm", "ascii_p2_negate",
        yaml.replace("negate: 0", "negate: 1").encode() + SEP +
        b"P2\n4 2\n255\n0 205 254 10\n100 150 200 250\n")
    put("grid_pgm", "no_optional_keys",
        b"image: map.pgm\nresolution: 1\norigin: [0, 0, 0]\n" + SEP + b"P5\n2 2\n255\n\x00\xfe\xcd\x00")


def lanes():
    put("lanes_yaml", "t_junction.yaml", read("data/lanes/t_junction.yaml"))
    put("lanes_yaml", "two_lanes.yaml",
        "version: 1\ndescription: two lanes\nlanes:\n"
        "  - {id: 1, centerline: [[0, 0], [10, 0]], width_m: 3.5, successors: [2]}\n"
        "  - id: 2\n    centerline: [[10, 0], [20, 5], [30, 5]]\n    width_m: 3.0\n"
        "    speed_limit_mps: 8.0\n    predecessors: [1]\n    is_intersection: true\n")
    # Lanelet2: a few lanelets with their ways and nodes (the whole map is 580 KB).
    osm = read("data/lanelet2/mapping_example.osm", "r")
    nodes = {m.group(1): m.group(0) for m in re.finditer(r"  <node id='(-?\d+)'.*?(?:/>|</node>)", osm, re.S)}
    ways = {m.group(1): m.group(0) for m in re.finditer(r"  <way id='(-?\d+)'.*?</way>", osm, re.S)}
    rels = [m.group(0) for m in re.finditer(r"  <relation id='(-?\d+)'.*?</relation>", osm, re.S)]
    lanelets = [r for r in rels if "v='lanelet'" in r]
    for name, picked in (("six_lanelets.osm", lanelets[:6]), ("mixed.osm", lanelets[20:24] + [r for r in rels if "v='lanelet'" not in r][:2])):
        way_ids = []
        for r in picked:
            way_ids += re.findall(r"type='way' ref='(-?\d+)'", r)
        node_ids = []
        for w in way_ids:
            node_ids += re.findall(r"<nd ref='(-?\d+)'", ways.get(w, ""))
        body = "".join(nodes[n] + "\n" for n in dict.fromkeys(node_ids) if n in nodes)
        body += "".join(ways[w] + "\n" for w in dict.fromkeys(way_ids) if w in ways)
        body += "".join(r + "\n" for r in picked)
        put("lanes_osm", name, "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n" + body + "</osm>\n")
    put("lanes_osm", "local_xy.osm",
        "<osm>\n<node id='1' lat='0' lon='0'><tag k='local_x' v='0'/><tag k='local_y' v='2'/></node>\n"
        "<node id='2' lat='0' lon='0'><tag k='local_x' v='10'/><tag k='local_y' v='2'/></node>\n"
        "<node id='3' lat='0' lon='0'><tag k='local_x' v='0'/><tag k='local_y' v='-1'/></node>\n"
        "<node id='4' lat='0' lon='0'><tag k='local_x' v='10'/><tag k='local_y' v='-1'/></node>\n"
        "<way id='10'><nd ref='1'/><nd ref='2'/></way>\n<way id='11'><nd ref='3'/><nd ref='4'/></way>\n"
        "<relation id='20'><member type='way' ref='10' role='left'/><member type='way' ref='11' role='right'/>"
        "<tag k='type' v='lanelet'/><tag k='subtype' v='road'/><tag k='speed_limit' v='30 mph'/></relation>\n</osm>\n")
    # AV2: a connected handful of lane segments.
    av2 = json.loads(read("data/av2_7fab2350/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json"))
    segs = av2["lane_segments"]
    route = ["38114426", "38114349", "38114428", "38114332", "38109824"]
    small = {"lane_segments": {k: segs[k] for k in route if k in segs}}
    put("lanes_av2", "route_lanes.json", b"\x00" + json.dumps(small).encode())
    put("lanes_av2", "closed_check.json", b"\x01" + json.dumps(small, indent=1).encode())
    some = {"pedestrian_crossings": dict(list(av2["pedestrian_crossings"].items())[:1]),
            "lane_segments": dict(list(segs.items())[:12]),
            "drivable_areas": dict(list(av2["drivable_areas"].items())[:1])}
    put("lanes_av2", "twelve_lanes.json", b"\x00" + json.dumps(some).encode())


def csvs():
    poses = read("data/av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv")
    put("pose_csv", "av2_poses.csv", poses)
    rpy = ("# comment\nstamp_s,x,y,z,roll,pitch,yaw,speed_mps,accel_mps2\n"
           "0.0,0,0,0,0,0,0,5,0\n0.1,0.5,0,0,0,0,0.01,5.1,1\n0.2,1.0,0.01,0,0.001,0,0.02,5.2,1\n")
    put("pose_csv", "rpy_speed.csv", rpy)
    put("pose_csv", "stamp_ns_q.csv", "stamp_ns,tx_m,ty_m,tz_m,qw,qx,qy,qz\n1000000000,1,2,3,1,0,0,0\n")
    calib = read("data/av2_7fab2350/lidar_calibration_egovehicle_SE3_sensor.csv")
    manifest = ("name: fuzz\nclouds:\n  format: kitti\n  frame: ego\n  files:\n"
                "    - {file: cloud.bin, stamp_ns: 315966265259836000}\n"
                "    - {file: cloud.pcd, stamp_ns: 315966265360032000, format: pcd}\n"
                "poses:\n  file: poses.csv\n  tolerance_s: 0.01\n"
                "sensor:\n  file: calib.csv\n  name: up_lidar\n"
                "lane_map:\n  file: lanes.yaml\n  format: yaml\nroute: [1, 2]\n"
                "speeds:\n  file: speeds.csv\n"
                "ego: {length_m: 4.87, width_m: 1.85, center_x_m: 1.42}\n")
    speeds = "stamp_ns,speed_mps,accel_mps2\n315966265259836000,3.0,0.1\n315966265360032000,3.5,0.2\n"
    put("recording", "av2_like", manifest.encode() + SEP + poses + SEP + speeds.encode() + SEP + calib)
    inline = ("clouds:\n  files:\n    - {file: cloud.bin, stamp_s: 0.05}\n    - {file: cloud.bin, stamp_s: 0.15}\n"
              "poses: {file: poses.csv}\n"
              "sensor: {x: 1.35, y: 0, z: 1.64, roll: 0, pitch: 0, yaw: 0.1}\n"
              "lane_map:\n  file: lanes.yaml\n  format: lanelet2\n  origin: {lat: 49.0, lon: 8.4}\n"
              "route: [7]\n")
    put("recording", "inline_sensor", inline.encode() + SEP + rpy.encode())
    quat = ("clouds:\n  format: kitti5\n  files:\n    - {file: cloud.bin, stamp_s: 0.0}\n"
            "poses: {file: poses.csv}\nsensor: {x: 1, y: 0, z: 2, qw: 1, qx: 0, qy: 0, qz: 0}\n"
            "lane_map: {file: lanes.yaml, format: av2}\nroute: [1]\n")
    put("recording", "quaternion_sensor", quat.encode() + SEP + b"stamp_s,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n")


def configs():
    srq = read("services/config/srq.yaml")
    put("srq_config", "srq.yaml", srq)
    put("srq_config", "small.yaml", "risk:\n  srq:\n    horizon_s: 4.0\nplanning: {}\nmapping: {}\n")
    put("srq_config", "empty.yaml", "")
    service = read("services/config/srq_service.yaml").replace(
        b"../../data/samples/av2_7fab2350/recording.yaml", b"missing/recording.yaml")
    put("service_config", "shipped_example", service + SEP + srq)
    inline = ("srq_config: srq.yaml\ndds: {domain_id: 7, partition: fuzz, max_lag_s: 0.5, history_depth: 3}\n"
              "scene:\n  lane_map: {file: lanes.yaml, format: lanelet2, origin: {lat: 49, lon: 8.4}}\n"
              "  route: [1, 2]\n  sensor: {x: 1.35, y: 0, z: 1.64, roll: 0, pitch: 0, yaw: 0}\n"
              "  cloud_frame: ego\n  ego: {length_m: 4.6, width_m: 1.9, center_x_m: 0.0}\n")
    put("service_config", "inline_scene", inline.encode() + SEP + b"risk: {}\n")
    put("service_config", "planner_only", b"dds:\n  publish_heatmap: false\n  status_period_s: 2\n")
    for f in sorted(os.listdir(os.path.join(TOP, "eval", "scenarios"))):
        put("scenario", f, read("eval/scenarios/" + f))
    put("eval_config", "eval.yaml", read("eval/config/eval.yaml"))


def main():
    clouds()
    grids()
    lanes()
    csvs()
    configs()
    big = [(os.path.join(d, f), os.path.getsize(os.path.join(d, f)))
           for d, _, fs in os.walk(OUT) for f in fs if os.path.getsize(os.path.join(d, f)) > 100_000]
    if big:
        sys.exit("seeds over 100 KB: %s" % big)


def yaml_keys(texts):
    keys = set()
    for t in texts:
        keys.update(re.findall(r"(?:^|[{,\s])([a-z_][a-z0-9_]*):", t, re.M))
    return keys


def write_dict(target, tokens):
    d = os.path.join(TOP, "tests", "fuzz", "dict")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, target + ".dict"), "w") as f:
        f.write("# libFuzzer dictionary of fuzz_%s (generated by make_corpus.py)\n" % target)
        for tok in sorted(set(tokens)):
            esc = "".join(c if 32 <= ord(c) < 127 and c not in '"\\' else "\\x%02X" % ord(c)
                          for c in tok)
            f.write('"%s"\n' % esc)


def dicts():
    def corpus_texts(target):
        d = os.path.join(OUT, target)
        return [open(os.path.join(d, f), "rb").read().decode("latin-1") for f in sorted(os.listdir(d))]

    common = ["%%%%", "\n%%%%\n", ": ", "- ", "[", "]", "{", "}", "null", "true", "false", ".nan",
              ".inf", "-.inf", "1e308", "-1", "0x7fffffff", "&a", "*a", "!!str", "~"]
    for t in ("lanes_yaml", "srq_config", "service_config", "scenario", "eval_config", "recording",
              "grid_pgm"):
        keys = yaml_keys(corpus_texts(t))
        write_dict(t, [k + ":" for k in keys] + common)
    write_dict("grid_pgm", [k + ":" for k in yaml_keys(corpus_texts("grid_pgm"))] + common +
               ["P5\n", "P2\n", "P6\n", "255\n", "65535\n", "trinary", "scale", "raw", "map.pgm"])
    write_dict("pose_csv", ["stamp_s", "stamp_ns", "timestamp_ns", "x", "y", "z", "tx_m", "ty_m",
                            "tz_m", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw", "speed_mps",
                            "accel_mps2", ",", "\n", "#", "nan", "inf", "1e308", "-0"])
    write_dict("cloud_pcd", ["VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT",
                             "VIEWPOINT", "POINTS", "DATA", "ascii", "binary", "binary_compressed",
                             "intensity", " x y z", " F", " U", " I", " 8", " 4", " 2", " 1",
                             "\n", "nan"])
    write_dict("lanes_osm", ["<osm>", "</osm>", "<node", "</node>", "<way", "</way>", "<nd ref='",
                             "<relation", "</relation>", "<member type='way' ref='", "role='left'",
                             "role='right'", "<tag k='", "' v='", "/>", "id='", "lat='", "lon='",
                             "local_x", "local_y", "lanelet", "subtype", "road", "type",
                             "one_way", "no", "speed_limit", "km/h", "mph", "m/s", "highway"])
    write_dict("lanes_av2", ["lane_segments", "id", "is_intersection", "lane_type", "VEHICLE",
                             "left_lane_boundary", "right_lane_boundary", "successors",
                             "predecessors", "\"x\":", "\"y\":", "\"z\":", "null", "true",
                             "false", "[", "]", "{", "}", "1e400"])


if __name__ == "__main__":
    main()
    dicts()
