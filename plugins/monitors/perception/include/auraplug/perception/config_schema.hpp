// auraplug/perception/config_schema.hpp -- the JSON Schema of the perception monitor's config.
//
// Published by the plugin as its config schema (the host validates a task's config with it
// before create) and used by parse_config() itself; docs/perception.md explains each field.
#pragma once

namespace aura::perception {

inline constexpr const char* kConfigSchema = R"json({
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "perception monitor",
  "type": "object",
  "additionalProperties": false,
  "required": ["backend", "regions", "objects"],
  "properties": {
    "backend": {"enum": ["color", "aruco", "http"]},
    "color": {
      "type": "object", "additionalProperties": false, "required": ["labels"],
      "properties": {
        "labels": {
          "type": "object",
          "additionalProperties": {
            "type": "object", "additionalProperties": false, "required": ["ranges"],
            "properties": {
              "ranges": {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/hsv_range"}},
              "min_area_px": {"type": "integer", "minimum": 1}
            }
          }
        },
        "morph_kernel_px": {"type": "integer", "minimum": 0, "maximum": 51}
      }
    },
    "aruco": {
      "type": "object", "additionalProperties": false, "required": ["markers"],
      "properties": {
        "dictionary": {"enum": ["DICT_4X4_50", "DICT_4X4_100", "DICT_4X4_250", "DICT_4X4_1000",
                                 "DICT_5X5_50", "DICT_5X5_100", "DICT_5X5_250", "DICT_5X5_1000",
                                 "DICT_6X6_50", "DICT_6X6_100", "DICT_6X6_250", "DICT_6X6_1000",
                                 "DICT_7X7_50", "DICT_7X7_100", "DICT_7X7_250", "DICT_7X7_1000",
                                 "DICT_ARUCO_ORIGINAL"]},
        "markers": {
          "type": "object",
          "propertyNames": {"pattern": "^[0-9]{1,4}$"},
          "additionalProperties": {
            "type": "object", "additionalProperties": false, "required": ["label"],
            "properties": {
              "label": {"type": "string", "minLength": 1},
              "scale": {"type": "number", "exclusiveMinimum": 0, "maximum": 100}
            }
          }
        },
        "marker_length_m": {"type": "number", "exclusiveMinimum": 0},
        "camera": {
          "type": "object", "additionalProperties": false, "required": ["fx", "fy", "cx", "cy"],
          "properties": {
            "fx": {"type": "number", "exclusiveMinimum": 0},
            "fy": {"type": "number", "exclusiveMinimum": 0},
            "cx": {"type": "number"},
            "cy": {"type": "number"},
            "distortion": {"type": "array", "items": {"type": "number"}, "maxItems": 14}
          }
        }
      }
    },
    "http": {
      "type": "object", "additionalProperties": false, "required": ["url"],
      "properties": {
        "url": {"type": "string", "pattern": "^https?://"},
        "prompts": {"type": "array", "minItems": 1, "items": {"type": "string", "minLength": 1}},
        "timeout_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 600},
        "jpeg_quality": {"type": "integer", "minimum": 1, "maximum": 100},
        "min_score": {"type": "number", "minimum": 0, "maximum": 1}
      }
    },
    "regions": {"$ref": "#/$defs/label_ids"},
    "objects": {"$ref": "#/$defs/label_ids"},
    "storage_region": {"type": "string", "minLength": 1},
    "min_overlap": {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
    "proximity_max_px": {"type": "number", "minimum": 0},
    "identity_max_jump_px": {"type": "number", "exclusiveMinimum": 0},
    "region_fill": {"enum": ["convex_hull", "holes"]},
    "region_occlusion_ratio": {"type": "number", "minimum": 0, "maximum": 1},
    "occlusion_timeout_s": {"type": "number", "exclusiveMinimum": 0},
    "full_refresh_frames": {"type": "integer", "minimum": 0},
    "overlay": {
      "type": "object", "additionalProperties": false, "required": ["dir"],
      "properties": {
        "dir": {"type": "string", "minLength": 1},
        "every_n_frames": {"type": "integer", "minimum": 1}
      }
    },
    "schedule": {
      "type": "object", "additionalProperties": false,
      "properties": {
        "every_n_frames": {"type": "integer", "minimum": 1},
        "every_s": {"type": "number", "exclusiveMinimum": 0},
        "slow": {"type": "boolean"}
      }
    }
  },
  "$defs": {
    "hsv": {"type": "array", "minItems": 3, "maxItems": 3,
            "prefixItems": [{"type": "integer", "minimum": 0, "maximum": 179},
                            {"type": "integer", "minimum": 0, "maximum": 255},
                            {"type": "integer", "minimum": 0, "maximum": 255}]},
    "hsv_range": {"type": "object", "additionalProperties": false, "required": ["lo", "hi"],
                  "properties": {"lo": {"$ref": "#/$defs/hsv"}, "hi": {"$ref": "#/$defs/hsv"}}},
    "label_ids": {
      "type": "object",
      "additionalProperties": {"type": "array", "minItems": 1, "uniqueItems": true,
                               "items": {"type": "string", "minLength": 1}}
    }
  }
})json";

}  // namespace aura::perception
