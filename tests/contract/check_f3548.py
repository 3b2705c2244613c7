#!/usr/bin/env python3
"""Compares the F3548 schemas of veer's openapi.yaml with InterUSS's utm.yaml.

    python3 tests/contract/check_f3548.py path/to/astm-utm-protocol/utm.yaml

For every F3548 message veer speaks, prints each difference in field names, required
fields, types, formats, enums and bounds; DESIGN §9.7 lists the ones veer makes on purpose.
Needs PyYAML. Exits 1 when a difference is not one of those.
"""
import sys

import yaml

NAMES = ["LatLngPoint", "Altitude", "Radius", "Time", "Circle", "Polygon", "Volume3D",
         "Volume4D", "OperationalIntentReference", "OperationalIntentDetails",
         "OperationalIntent"]
KEYS = ["type", "format", "enum", "minimum", "maximum", "minItems", "minLength",
        "maxLength", "default"]
# veer's leniencies on input (DESIGN §9.7): a partial or missing reference, any id.
INTENDED = {
    ("OperationalIntentReference", "required"),
    ("OperationalIntent", "required"),
    ("OperationalIntentReference", "id"),
    ("OperationalIntentReference", "subscription_id"),
}


def main(theirs_path):
    ours = yaml.safe_load(open("openapi.yaml"))["components"]["schemas"]
    theirs = yaml.safe_load(open(theirs_path))["components"]["schemas"]

    def resolve(s, into):
        # Follow `$ref`s and the API's one-branch `anyOf` wrappers down to the definition.
        while True:
            if "$ref" in s:
                s = into[s["$ref"].split("/")[-1]]
            elif "anyOf" in s and len(s["anyOf"]) == 1:
                s = resolve(s["anyOf"][0], into)
            else:
                return s

    def bound(s, key):
        # OpenAPI 3.0's boolean exclusiveMinimum is 3.1's number.
        if key == "minimum" and s.get("exclusiveMinimum") is True:
            return ("exclusive", s["minimum"])
        if key == "minimum" and isinstance(s.get("exclusiveMinimum"), (int, float)) \
                and not isinstance(s.get("exclusiveMinimum"), bool):
            return ("exclusive", s["exclusiveMinimum"])
        return s.get(key)

    unexpected = 0
    for name in NAMES:
        o, t = ours[name], theirs[name]
        found = []
        if set(o["properties"]) != set(t["properties"]):
            found.append(("fields", sorted(set(o["properties"]) ^ set(t["properties"]))))
        if set(o.get("required", [])) != set(t.get("required", [])):
            found.append(("required", o.get("required"), t.get("required")))
        for field in t["properties"]:
            tf = resolve(t["properties"][field], theirs)
            of = resolve(o["properties"].get(field, {}), ours)
            if "properties" in tf:
                continue
            for key in KEYS:
                if bound(of, key) != bound(tf, key):
                    found.append((field, key, bound(of, key), bound(tf, key)))
        for d in found:
            intended = (name, d[0]) in INTENDED
            unexpected += not intended
            print(("intended  " if intended else "DIFFERENT ") + name, *d)
    print(f"{unexpected} unexpected differences")
    return 1 if unexpected else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
