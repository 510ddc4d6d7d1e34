#!/usr/bin/env python3
"""Convert a Khronos Vulkan-Profiles JSON file into a focustune device profile.

The input is either a requirements profile (e.g. profiles/VP_ANDROID_baseline_2022.json
in KhronosGroup/Vulkan-Profiles) or a gpuinfo.org export in the same format (e.g.
profiles/LunarG/VP_LUNARG_desktop_baseline_2024/vp_gpuinfo_*.json).  Both keep their
values in "capabilities": named blocks holding "properties" and "features", each a
dict of Vulkan structure names (VkPhysicalDeviceProperties with its "limits",
VkPhysicalDeviceVulkan11Properties, VkPhysicalDeviceSubgroupProperties, ...).  The
profile entry under "profiles" says which blocks apply (a string, or a list of
alternatives of which the first is taken) and may require other profiles ("profiles").

The output, printed on stdout, is focustune's format (src/gpu/device_profile.h):
name, description, source, deviceType, limits, deviceLocalHeapBytes, features,
subgroup, notes.  Only values the input gives are written; everything the script had
to decide (a value missing, two structures disagreeing, a flag alias renamed, a
minimum assumed with --profile-minimums) is said in "notes".

    from_vulkan_profile.py INPUT.json --name NAME --description TEXT --source TEXT
        [--profile VP_NAME] [--with OTHER.json ...] [--device-type TYPE]
        [--profile-minimums] [--notes TEXT] [--output FILE]

--source and --notes may use {profile}, {label}, {date}, {version} and {api} (taken
from the selected profile entry).  Plain Python 3, no third-party modules.
"""

import argparse
import json
import re
import sys

# The limits focustune's format holds, in the order they are written
# (src/gpu/device_profile.cpp accepts exactly these, plus the boolean below).
LIMITS = [
    "maxComputeSharedMemorySize",
    "maxComputeWorkGroupInvocations",
    "maxComputeWorkGroupSize",
    "maxComputeWorkGroupCount",
    "maxPerStageDescriptorStorageBuffers",
    "maxPerStageDescriptorUniformBuffers",
    "maxPerStageDescriptorSampledImages",
    "maxPerStageDescriptorStorageImages",
    "maxPerStageResources",
    "maxDescriptorSetStorageBuffers",
    "maxDescriptorSetUniformBuffers",
    "maxDescriptorSetSampledImages",
    "maxBoundDescriptorSets",
    "maxStorageBufferRange",
    "maxUniformBufferRange",
    "maxTexelBufferElements",
    "minStorageBufferOffsetAlignment",
    "minUniformBufferOffsetAlignment",
    "minTexelBufferOffsetAlignment",
    "maxPushConstantsSize",
    "maxMemoryAllocationCount",
    "nonCoherentAtomSize",
]
ARRAY_LIMITS = {"maxComputeWorkGroupSize", "maxComputeWorkGroupCount"}
# For a requirements profile that merges several blocks: a smaller value is the
# stricter requirement for these, a larger one for every other limit.
SMALLER_IS_STRICTER = {
    "minStorageBufferOffsetAlignment",
    "minUniformBufferOffsetAlignment",
    "minTexelBufferOffsetAlignment",
    "nonCoherentAtomSize",
}
FEATURES = ["shaderFloat16", "storageBuffer16BitAccess", "storageBuffer8BitAccess", "subgroupSizeControl"]
# Where each feature lives: the core structure first, then the extension structures
# (names compared without their KHR/EXT suffix).
FEATURE_STRUCTS = {
    "shaderFloat16": ["VkPhysicalDeviceVulkan12Features", "VkPhysicalDeviceShaderFloat16Int8Features",
                      "VkPhysicalDeviceFloat16Int8Features"],
    "storageBuffer16BitAccess": ["VkPhysicalDeviceVulkan11Features", "VkPhysicalDevice16BitStorageFeatures"],
    "storageBuffer8BitAccess": ["VkPhysicalDeviceVulkan12Features", "VkPhysicalDevice8BitStorageFeatures"],
    "subgroupSizeControl": ["VkPhysicalDeviceVulkan13Features", "VkPhysicalDeviceSubgroupSizeControlFeatures"],
}
DEVICE_TYPES = [
    "VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU",
    "VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU",
    "VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU",
    "VK_PHYSICAL_DEVICE_TYPE_CPU",
]
# Flag names focustune's reader knows, and aliases with the same bit value renamed to them.
STAGE_NAMES = [
    "VK_SHADER_STAGE_VERTEX_BIT", "VK_SHADER_STAGE_TESSELLATION_CONTROL_BIT",
    "VK_SHADER_STAGE_TESSELLATION_EVALUATION_BIT", "VK_SHADER_STAGE_GEOMETRY_BIT",
    "VK_SHADER_STAGE_FRAGMENT_BIT", "VK_SHADER_STAGE_COMPUTE_BIT", "VK_SHADER_STAGE_ALL_GRAPHICS",
    "VK_SHADER_STAGE_ALL", "VK_SHADER_STAGE_TASK_BIT_EXT", "VK_SHADER_STAGE_MESH_BIT_EXT",
    "VK_SHADER_STAGE_RAYGEN_BIT_KHR", "VK_SHADER_STAGE_ANY_HIT_BIT_KHR", "VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR",
    "VK_SHADER_STAGE_MISS_BIT_KHR", "VK_SHADER_STAGE_INTERSECTION_BIT_KHR", "VK_SHADER_STAGE_CALLABLE_BIT_KHR",
]
STAGE_ALIASES = {
    "VK_SHADER_STAGE_TASK_BIT_NV": "VK_SHADER_STAGE_TASK_BIT_EXT",
    "VK_SHADER_STAGE_MESH_BIT_NV": "VK_SHADER_STAGE_MESH_BIT_EXT",
    "VK_SHADER_STAGE_RAYGEN_BIT_NV": "VK_SHADER_STAGE_RAYGEN_BIT_KHR",
    "VK_SHADER_STAGE_ANY_HIT_BIT_NV": "VK_SHADER_STAGE_ANY_HIT_BIT_KHR",
    "VK_SHADER_STAGE_CLOSEST_HIT_BIT_NV": "VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR",
    "VK_SHADER_STAGE_MISS_BIT_NV": "VK_SHADER_STAGE_MISS_BIT_KHR",
    "VK_SHADER_STAGE_INTERSECTION_BIT_NV": "VK_SHADER_STAGE_INTERSECTION_BIT_KHR",
    "VK_SHADER_STAGE_CALLABLE_BIT_NV": "VK_SHADER_STAGE_CALLABLE_BIT_KHR",
}
OPERATION_NAMES = [
    "VK_SUBGROUP_FEATURE_BASIC_BIT", "VK_SUBGROUP_FEATURE_VOTE_BIT", "VK_SUBGROUP_FEATURE_ARITHMETIC_BIT",
    "VK_SUBGROUP_FEATURE_BALLOT_BIT", "VK_SUBGROUP_FEATURE_SHUFFLE_BIT", "VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT",
    "VK_SUBGROUP_FEATURE_CLUSTERED_BIT", "VK_SUBGROUP_FEATURE_QUAD_BIT", "VK_SUBGROUP_FEATURE_PARTITIONED_BIT_NV",
    "VK_SUBGROUP_FEATURE_ROTATE_BIT_KHR", "VK_SUBGROUP_FEATURE_ROTATE_CLUSTERED_BIT_KHR",
]
OPERATION_ALIASES = {
    "VK_SUBGROUP_FEATURE_ROTATE_BIT": "VK_SUBGROUP_FEATURE_ROTATE_BIT_KHR",
    "VK_SUBGROUP_FEATURE_ROTATE_CLUSTERED_BIT": "VK_SUBGROUP_FEATURE_ROTATE_CLUSTERED_BIT_KHR",
    "VK_SUBGROUP_FEATURE_PARTITIONED_BIT_EXT": "VK_SUBGROUP_FEATURE_PARTITIONED_BIT_NV",
}
VK11_MINIMUM_STAGES = ["VK_SHADER_STAGE_COMPUTE_BIT"]
VK11_MINIMUM_OPERATIONS = ["VK_SUBGROUP_FEATURE_BASIC_BIT"]

SUFFIX = re.compile(r"(KHR|EXT|NV|NVX|AMD|INTEL|ARM|QCOM|VALVE|GOOGLE|MESA|HUAWEI|IMG|MVK)$")


class ConversionError(Exception):
    pass


def base_name(struct_name):
    """A structure name without its vendor suffix: ...FeaturesKHR -> ...Features."""
    return SUFFIX.sub("", struct_name)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise ConversionError(f"cannot read {path}: {e}")


class Blocks:
    """The capability blocks a profile selects, in order, with where each came from."""

    def __init__(self):
        self.items = []  # (origin, block)
        self.notes = []

    def structs(self, kind):
        """Every (origin, base structure name, structure) of kind 'properties' or 'features'."""
        for origin, block in self.items:
            for name, value in block.get(kind, {}).items():
                if name in ("VkPhysicalDeviceProperties2", "VkPhysicalDeviceFeatures2") and isinstance(value, dict):
                    inner = value.get("properties" if kind == "properties" else "features")
                    if isinstance(inner, dict):
                        yield origin, name.replace("2", ""), inner
                        continue
                yield origin, base_name(name), value


def select_profile(documents, wanted):
    """The (document, profile name, profile entry) to convert."""
    doc = documents[0]
    profiles = doc.get("profiles", {})
    if not profiles:
        raise ConversionError("the input has no 'profiles' entry")
    if wanted:
        if wanted not in profiles:
            raise ConversionError(f"no profile {wanted} in the input (it has {', '.join(profiles)})")
        return wanted, profiles[wanted]
    if len(profiles) != 1:
        raise ConversionError(f"the input holds several profiles ({', '.join(profiles)}); choose one with --profile")
    name = next(iter(profiles))
    return name, profiles[name]


def find_profile(documents, name):
    for doc in documents:
        if name in doc.get("profiles", {}):
            return doc, doc["profiles"][name]
    return None, None


def collect_blocks(documents, profile_name, entry, blocks, seen):
    if profile_name in seen:
        return
    seen.add(profile_name)
    doc, _ = find_profile(documents, profile_name)
    for required in entry.get("profiles", []):
        req_doc, req_entry = find_profile(documents, required)
        if req_entry is None:
            raise ConversionError(f"profile {profile_name} requires profile {required}, which is not in the input; "
                                  f"give the file that defines it with --with")
        collect_blocks(documents, required, req_entry, blocks, seen)
        blocks.notes.append(f"Includes the capabilities of {required}, which {profile_name} requires.")
    capabilities = doc.get("capabilities", {})
    for cap in entry.get("capabilities", []):
        if isinstance(cap, list):
            if not cap:
                continue
            chosen = cap[0]
            blocks.notes.append(f"{profile_name} accepts any one of the capability blocks {', '.join(cap)}; "
                                f"the first, {chosen}, was used.")
            cap = chosen
        if cap not in capabilities:
            raise ConversionError(f"profile {profile_name} names capability block '{cap}', which the file lacks")
        blocks.items.append((f"{profile_name}/{cap}", capabilities[cap]))


def whole(value, what):
    if isinstance(value, bool):
        raise ConversionError(f"{what} is a boolean where a number belongs")
    if isinstance(value, float):
        if not value.is_integer():
            raise ConversionError(f"{what} = {value} is not a whole number")
        value = int(value)
    if not isinstance(value, int) or value < 0:
        raise ConversionError(f"{what} = {value!r} is not a whole number >= 0")
    return value


def stricter(name, a, b):
    if name in ARRAY_LIMITS:
        return [stricter(name + "[]", x, y) for x, y in zip(a, b)]
    return min(a, b) if name in SMALLER_IS_STRICTER else max(a, b)


def read_limits(blocks, notes):
    limits = {}
    timestamp = None
    for origin, struct, value in blocks.structs("properties"):
        if struct != "VkPhysicalDeviceProperties" or not isinstance(value.get("limits"), dict):
            continue
        src = value["limits"]
        for name in LIMITS:
            if name not in src:
                continue
            if name in ARRAY_LIMITS:
                v = src[name]
                if not isinstance(v, list) or len(v) != 3:
                    raise ConversionError(f"{origin}: {name} must hold 3 values")
                v = [whole(x, f"{origin}: {name}") for x in v]
            else:
                v = whole(src[name], f"{origin}: {name}")
            limits[name] = stricter(name, limits[name], v) if name in limits else v
        if "timestampComputeAndGraphics" in src:
            t = src["timestampComputeAndGraphics"]
            if not isinstance(t, bool):
                raise ConversionError(f"{origin}: timestampComputeAndGraphics must be true or false")
            timestamp = t if timestamp is None else (timestamp or t)
    # maxMemoryAllocationSize: VkPhysicalDeviceMaintenance3Properties, else Vulkan11Properties.
    values = {}
    for origin, struct, value in blocks.structs("properties"):
        if struct in ("VkPhysicalDeviceMaintenance3Properties", "VkPhysicalDeviceVulkan11Properties") \
                and "maxMemoryAllocationSize" in value:
            values.setdefault(struct, whole(value["maxMemoryAllocationSize"], f"{origin}: maxMemoryAllocationSize"))
    for struct in ("VkPhysicalDeviceMaintenance3Properties", "VkPhysicalDeviceVulkan11Properties"):
        if struct in values:
            limits["maxMemoryAllocationSize"] = values[struct]
            other = [s for s in values if s != struct and values[s] != values[struct]]
            if other:
                notes.append(f"maxMemoryAllocationSize is {values[struct]} in {struct} but {values[other[0]]} in "
                             f"{other[0]}; the first was used.")
            break
    if timestamp is not None:
        limits["timestampComputeAndGraphics"] = timestamp
    missing = [n for n in LIMITS + ["maxMemoryAllocationSize", "timestampComputeAndGraphics"] if n not in limits]
    if missing:
        notes.append("The source gives no " + ", ".join(missing) + "; left out.")
    ordered = {}
    for name in LIMITS + ["maxMemoryAllocationSize", "timestampComputeAndGraphics"]:
        if name in limits:
            ordered[name] = limits[name]
    return ordered


def read_features(blocks, notes):
    found = {}  # feature -> {struct: value}
    for origin, struct, value in blocks.structs("features"):
        for feature, structs in FEATURE_STRUCTS.items():
            if struct in structs and feature in value:
                v = value[feature]
                if not isinstance(v, bool):
                    raise ConversionError(f"{origin}: {struct}.{feature} must be true or false")
                prev = found.setdefault(feature, {}).get(struct)
                found[feature][struct] = v if prev is None else (prev or v)
    features = {}
    for feature in FEATURES:
        if feature not in found:
            continue
        by_struct = found[feature]
        first = next(s for s in FEATURE_STRUCTS[feature] if s in by_struct)
        features[feature] = by_struct[first]
        disagree = [f"{s} says {str(v).lower()}" for s, v in by_struct.items() if v != by_struct[first]]
        if disagree:
            notes.append(f"{feature}: {first} says {str(by_struct[first]).lower()} but "
                         f"{', '.join(disagree)}; {first} was used.")
    return features


def flag_list(values, known, aliases, what, notes):
    if not isinstance(values, list):
        raise ConversionError(f"{what} must be a list of flag names")
    out = []
    renamed = []
    for v in values:
        name = aliases.get(v, v)
        if name != v:
            renamed.append(f"{v} as {name}")
        if name not in known:
            raise ConversionError(f"{what} holds {v}, a flag focustune's reader does not know")
        if name not in out:
            out.append(name)
    if renamed:
        notes.append(f"In {what}, written under the names focustune reads (same bit values): "
                     + "; ".join(renamed) + ".")
    return out


def read_subgroup(blocks, notes):
    sub = {}
    # VkPhysicalDeviceSubgroupProperties, else VkPhysicalDeviceVulkan11Properties.
    direct, core = None, None
    for origin, struct, value in blocks.structs("properties"):
        if struct == "VkPhysicalDeviceSubgroupProperties" and direct is None:
            direct = (origin, value)
        if struct == "VkPhysicalDeviceVulkan11Properties" and core is None and (
                "subgroupSize" in value or "subgroupSupportedStages" in value):
            core = (origin, value)
    fields = [("subgroupSize", "subgroupSize", "subgroupSize"),
              ("supportedStages", "supportedStages", "subgroupSupportedStages"),
              ("supportedOperations", "supportedOperations", "subgroupSupportedOperations")]
    for key, direct_key, core_key in fields:
        chosen = None
        if direct and direct_key in direct[1]:
            chosen = ("VkPhysicalDeviceSubgroupProperties", direct[1][direct_key])
        elif core and core_key in core[1]:
            chosen = ("VkPhysicalDeviceVulkan11Properties", core[1][core_key])
        if chosen is None:
            continue
        where = f"{chosen[0]}.{direct_key if chosen[0] == 'VkPhysicalDeviceSubgroupProperties' else core_key}"
        if direct and core and direct_key in direct[1] and core_key in core[1]:
            a, b = direct[1][direct_key], core[1][core_key]
            if (sorted(a) if isinstance(a, list) else a) != (sorted(b) if isinstance(b, list) else b):
                notes.append(f"VkPhysicalDeviceSubgroupProperties.{direct_key} ({_show(a)}) and "
                             f"VkPhysicalDeviceVulkan11Properties.{core_key} ({_show(b)}) disagree in the source; "
                             f"the first was used.")
        if key == "subgroupSize":
            sub[key] = whole(chosen[1], where)
        elif key == "supportedStages":
            sub[key] = flag_list(chosen[1], STAGE_NAMES, STAGE_ALIASES, where, notes)
        else:
            sub[key] = flag_list(chosen[1], OPERATION_NAMES, OPERATION_ALIASES, where, notes)
    # Size control: VkPhysicalDeviceVulkan13Properties, else VkPhysicalDeviceSubgroupSizeControlProperties.
    for wanted in ("VkPhysicalDeviceVulkan13Properties", "VkPhysicalDeviceSubgroupSizeControlProperties"):
        for origin, struct, value in blocks.structs("properties"):
            if struct == wanted and "minSubgroupSize" in value and "maxSubgroupSize" in value:
                sub["minSubgroupSize"] = whole(value["minSubgroupSize"], f"{origin}: minSubgroupSize")
                sub["maxSubgroupSize"] = whole(value["maxSubgroupSize"], f"{origin}: maxSubgroupSize")
                break
        if "minSubgroupSize" in sub:
            break
    order = ["subgroupSize", "minSubgroupSize", "maxSubgroupSize", "supportedStages", "supportedOperations"]
    return {k: sub[k] for k in order if k in sub}


def _show(v):
    return ", ".join(v) if isinstance(v, list) else str(v)


def read_device_type(blocks):
    for origin, struct, value in blocks.structs("properties"):
        if struct == "VkPhysicalDeviceProperties" and "deviceType" in value:
            t = value["deviceType"]
            if t not in DEVICE_TYPES:
                raise ConversionError(f"{origin}: deviceType {t!r} is not a VK_PHYSICAL_DEVICE_TYPE_* name")
            return t
    return None


def read_heap(blocks, notes):
    best = None
    for origin, struct, value in blocks.structs("properties"):
        if struct != "VkPhysicalDeviceMemoryProperties":
            continue
        heaps = value.get("memoryHeaps", [])
        if isinstance(heaps, dict):  # some writers key the heaps by index
            heaps = list(heaps.values())
        for i, heap in enumerate(heaps):
            flags = heap.get("flags", [])
            local = (flags & 1) != 0 if isinstance(flags, int) else "VK_MEMORY_HEAP_DEVICE_LOCAL_BIT" in flags
            if local:
                size = whole(heap.get("size"), f"{origin}: memoryHeaps[{i}].size")
                best = size if best is None else max(best, size)
    if best is None:
        notes.append("The source gives no memory heaps, so deviceLocalHeapBytes is left out.")
    return best


def api_version(entry):
    text = str(entry.get("api-version", ""))
    m = re.match(r"(\d+)\.(\d+)", text)
    return (int(m.group(1)), int(m.group(2))) if m else None


def convert(args):
    documents = [load(args.input)] + [load(p) for p in args.with_files]
    profile_name, entry = select_profile(documents, args.profile)
    blocks = Blocks()
    collect_blocks(documents, profile_name, entry, blocks, set())
    notes = list(blocks.notes)

    out = {"name": args.name}
    if args.description:
        out["description"] = args.description
    history = entry.get("history") or [{}]
    fields = {
        "profile": profile_name,
        "label": entry.get("label", ""),
        "date": history[0].get("date", ""),
        "version": entry.get("version", ""),
        "api": entry.get("api-version", ""),
    }
    try:
        out["source"] = args.source.format(**fields)
    except (KeyError, IndexError, ValueError) as e:
        raise ConversionError(f"--source: bad placeholder ({e}); use {{profile}}, {{label}}, {{date}}, "
                              f"{{version}} or {{api}}")

    source_type = read_device_type(blocks)
    if source_type and args.device_type and source_type != args.device_type:
        raise ConversionError(f"the source says deviceType {source_type}, --device-type says {args.device_type}")
    if source_type:
        out["deviceType"] = source_type
    elif args.device_type:
        out["deviceType"] = args.device_type
        notes.append(f"The source has no deviceType; {args.device_type} was given with --device-type"
                     + (f" ({args.device_type_reason})." if args.device_type_reason else "."))
    else:
        notes.append("The source has no deviceType and none was given; left out.")

    limits = read_limits(blocks, notes)
    if limits:
        out["limits"] = limits
    heap = read_heap(blocks, notes)
    if heap is not None:
        out["deviceLocalHeapBytes"] = heap

    features = read_features(blocks, notes)
    subgroup = read_subgroup(blocks, notes)
    if args.profile_minimums:
        assumed = [f for f in FEATURES if f not in features]
        for f in assumed:
            features[f] = False
        if assumed:
            notes.append("The profile does not require " + ", ".join(assumed) + ", so a conforming device may "
                         "lack them: written false.")
        if "supportedStages" not in subgroup and "supportedOperations" not in subgroup:
            version = api_version(entry)
            if version and version >= (1, 1):
                subgroup["supportedStages"] = list(VK11_MINIMUM_STAGES)
                subgroup["supportedOperations"] = list(VK11_MINIMUM_OPERATIONS)
                notes.append(f"The profile gives no subgroup properties; its api-version {entry.get('api-version')} "
                             "implies the Vulkan 1.1 minimum, written here: subgroupSupportedStages must include "
                             "VK_SHADER_STAGE_COMPUTE_BIT and subgroupSupportedOperations must include "
                             "VK_SUBGROUP_FEATURE_BASIC_BIT. The minimum subgroupSize (1) says nothing useful, "
                             "so subgroupSize is left out.")
    else:
        missing = [f for f in FEATURES if f not in features]
        if missing:
            notes.append("The source gives no " + ", ".join(missing) + " feature; left out.")
        if not subgroup:
            notes.append("The source gives no subgroup properties; left out.")
    if features:
        out["features"] = {f: features[f] for f in FEATURES if f in features}
    if subgroup:
        out["subgroup"] = subgroup
    try:
        given = args.notes.format(**fields) if args.notes else ""
    except (KeyError, IndexError, ValueError) as e:
        raise ConversionError(f"--notes: bad placeholder ({e})")
    all_notes = ([given] if given else []) + notes
    if all_notes:
        out["notes"] = " ".join(all_notes)
    return out


def dump(value, indent=0):
    """JSON with two-space indents and short lists of scalars on one line."""
    pad = "  " * indent
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{pad}  {json.dumps(k)}: {dump(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list):
        if all(not isinstance(v, (dict, list)) for v in value):
            one_line = "[" + ", ".join(json.dumps(v) for v in value) + "]"
            if len(one_line) + len(pad) <= 100:
                return one_line
        items = [f"{pad}  {dump(v, indent + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value, ensure_ascii=False)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("input", help="a Khronos Vulkan-Profiles JSON file (requirements profile or gpuinfo export)")
    p.add_argument("--name", required=True, help="the profile's name (also its file name, profiles/NAME.json)")
    p.add_argument("--description", default="", help="one line: what the profile stands for")
    p.add_argument("--source", required=True,
                   help="where the values come from; may use {profile} {label} {date} {version} {api}")
    p.add_argument("--profile", help="which profile of the input to convert, when it holds several")
    p.add_argument("--with", dest="with_files", action="append", default=[], metavar="FILE",
                   help="another profile file, for profiles the selected one requires")
    p.add_argument("--device-type", choices=DEVICE_TYPES,
                   help="deviceType to write when the source has none (an error if the source disagrees)")
    p.add_argument("--device-type-reason", default="", help="why --device-type holds, said in notes")
    p.add_argument("--profile-minimums", action="store_true",
                   help="the input is a requirements profile: write each of the four features it does not "
                        "require as false, and the Vulkan 1.1 subgroup minimum when it gives no subgroup "
                        "properties and its api-version is 1.1 or later")
    p.add_argument("--notes", default="", help="text put first in notes; may use the --source placeholders")
    p.add_argument("--output", help="write here instead of stdout")
    args = p.parse_args(argv)
    try:
        text = dump(convert(args)) + "\n"
    except ConversionError as e:
        print(f"from_vulkan_profile.py: {e}", file=sys.stderr)
        return 1
    if args.output:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
