//! JSON-schema documents of the Foxglove types in [`super`], generated from small
//! builders (one definition each of `Vector3`, `Pose`, `Color`, … where the
//! published files inline copies). Shape, titles, types, integer bounds, enum
//! values and `required` lists follow Foxglove's published schemas (foxglove-sdk
//! `schemas/jsonschema/`); the descriptions are ours.

use std::sync::OnceLock;

use serde_json::{json, Value};

use super::{FoxgloveSchema, FrameTransform, FrameTransforms, Log, SceneEntity, SceneUpdate};

fn object(title: &str, description: &str, props: &[(&str, Value)]) -> Value {
    let mut map = serde_json::Map::new();
    for (k, v) in props {
        map.insert((*k).to_string(), v.clone());
    }
    let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    let mut o = json!({ "type": "object", "properties": map, "required": required });
    if !title.is_empty() {
        o["title"] = json!(title);
    }
    o["description"] = json!(description);
    o
}

fn described(mut node: Value, description: &str) -> Value {
    node["description"] = json!(description);
    node
}

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn boolean(description: &str) -> Value {
    json!({ "type": "boolean", "description": description })
}

fn string(description: &str) -> Value {
    json!({ "type": "string", "description": description })
}

fn array(items: Value, description: &str) -> Value {
    json!({ "type": "array", "items": items, "description": description })
}

fn time(description: &str) -> Value {
    json!({
        "type": "object", "title": "time", "description": description,
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        }
    })
}

fn duration(description: &str) -> Value {
    json!({
        "type": "object", "title": "duration", "description": description,
        "properties": {
            "sec": { "type": "integer" },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        }
    })
}

fn enumeration(title: &str, description: &str, values: &[(&str, u8)]) -> Value {
    let one_of: Vec<Value> = values
        .iter()
        .map(|(name, v)| json!({ "title": name, "const": v }))
        .collect();
    json!({ "title": title, "description": description, "oneOf": one_of })
}

fn vector3(description: &str) -> Value {
    object(
        "foxglove.Vector3",
        description,
        &[("x", number("x")), ("y", number("y")), ("z", number("z"))],
    )
}

fn point3() -> Value {
    object(
        "foxglove.Point3",
        "A point in 3-D space",
        &[("x", number("x")), ("y", number("y")), ("z", number("z"))],
    )
}

fn quaternion(description: &str) -> Value {
    object(
        "foxglove.Quaternion",
        description,
        &[
            ("x", number("x")),
            ("y", number("y")),
            ("z", number("z")),
            ("w", number("w")),
        ],
    )
}

fn pose(description: &str) -> Value {
    object(
        "foxglove.Pose",
        description,
        &[
            ("position", vector3("Position")),
            ("orientation", quaternion("Orientation")),
        ],
    )
}

fn color(description: &str) -> Value {
    object(
        "foxglove.Color",
        description,
        &[
            ("r", number("Red, 0 to 1")),
            ("g", number("Green, 0 to 1")),
            ("b", number("Blue, 0 to 1")),
            ("a", number("Alpha, 0 to 1")),
        ],
    )
}

fn indices() -> Value {
    array(
        json!({ "type": "integer", "minimum": 0 }),
        "Indices into points (empty: points in order)",
    )
}

fn frame_transform() -> Value {
    object(
        "foxglove.FrameTransform",
        "Pose of a child frame in a parent frame: translation, then rotation",
        &[
            ("timestamp", time("Time of the transform")),
            ("parent_frame_id", string("Parent frame")),
            ("child_frame_id", string("Child frame")),
            ("translation", vector3("Child origin in the parent frame")),
            (
                "rotation",
                quaternion("Child orientation in the parent frame"),
            ),
        ],
    )
}

fn frame_transforms() -> Value {
    object(
        "foxglove.FrameTransforms",
        "An array of FrameTransform messages",
        &[("transforms", array(frame_transform(), "The transforms"))],
    )
}

fn scene_entity() -> Value {
    let arrow = object(
        "foxglove.ArrowPrimitive",
        "An arrow",
        &[
            ("pose", pose("Tail position and direction (+x)")),
            ("shaft_length", number("Shaft length")),
            ("shaft_diameter", number("Shaft diameter")),
            ("head_length", number("Head length")),
            ("head_diameter", number("Head diameter")),
            ("color", color("Colour")),
        ],
    );
    let cube = object(
        "foxglove.CubePrimitive",
        "A box",
        &[
            ("pose", pose("Centre and orientation")),
            ("size", vector3("Edge lengths")),
            ("color", color("Colour")),
        ],
    );
    let sphere = object(
        "foxglove.SpherePrimitive",
        "A sphere or ellipsoid",
        &[
            ("pose", pose("Centre and orientation")),
            ("size", vector3("Diameters")),
            ("color", color("Colour")),
        ],
    );
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        "A cylinder or truncated cone, flat faces normal to z",
        &[
            ("pose", pose("Centre and orientation")),
            ("size", vector3("Bounding box size")),
            ("bottom_scale", number("Bottom face diameter ratio, 0 to 1")),
            ("top_scale", number("Top face diameter ratio, 0 to 1")),
            ("color", color("Colour")),
        ],
    );
    let line = object(
        "foxglove.LinePrimitive",
        "Points joined by lines",
        &[
            (
                "type",
                enumeration(
                    "foxglove.LineType",
                    "How points are joined",
                    &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
                ),
            ),
            ("pose", pose("Origin of the points")),
            ("thickness", number("Thickness")),
            (
                "scale_invariant",
                boolean("Thickness in pixels instead of world units"),
            ),
            ("points", array(point3(), "Points")),
            ("color", color("Colour of the whole line")),
            ("colors", array(color("Colour"), "Per-point colours")),
            ("indices", indices()),
        ],
    );
    let triangles = object(
        "foxglove.TriangleListPrimitive",
        "Triangles",
        &[
            ("pose", pose("Origin of the vertices")),
            ("points", array(point3(), "Vertices, in triples")),
            ("color", color("Colour of the whole shape")),
            ("colors", array(color("Colour"), "Per-vertex colours")),
            ("indices", indices()),
        ],
    );
    let text = object(
        "foxglove.TextPrimitive",
        "A text label",
        &[
            ("pose", pose("Centre and orientation of the text")),
            ("billboard", boolean("Always face the camera")),
            ("font_size", number("Font size")),
            ("scale_invariant", boolean("Font size in pixels")),
            ("color", color("Colour")),
            ("text", string("Text")),
        ],
    );
    let mut data = string("Embedded model");
    data["contentEncoding"] = json!("base64");
    let model = object(
        "foxglove.ModelPrimitive",
        "A 3-D model from a URL or embedded data",
        &[
            ("pose", pose("Origin of the model")),
            ("scale", vector3("Scale factors")),
            ("color", color("Colour used when override_color")),
            (
                "override_color",
                boolean("Use color instead of the model's materials"),
            ),
            ("url", string("Model URL")),
            ("media_type", string("Media type of the embedded data")),
            ("data", data),
        ],
    );
    let kv = object(
        "foxglove.KeyValuePair",
        "A key with its value",
        &[("key", string("Key")), ("value", string("Value"))],
    );
    object(
        "foxglove.SceneEntity",
        "An object in a 3-D scene, made of primitives sharing one frame",
        &[
            ("timestamp", time("Time of the entity")),
            ("frame_id", string("Frame of reference")),
            (
                "id",
                string("Identifier; replaces an earlier entity with the same id"),
            ),
            ("lifetime", duration("Auto-removal delay; zero keeps it")),
            ("frame_locked", boolean("Follow frame_id as it moves")),
            ("metadata", array(kv, "Annotations")),
            ("arrows", array(arrow, "Arrows")),
            ("cubes", array(cube, "Boxes")),
            ("spheres", array(sphere, "Spheres")),
            ("cylinders", array(cylinder, "Cylinders")),
            ("lines", array(line, "Lines")),
            ("triangles", array(triangles, "Triangle lists")),
            ("texts", array(text, "Texts")),
            ("models", array(model, "Models")),
        ],
    )
}

fn scene_update() -> Value {
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Removal of entities",
        &[
            ("timestamp", time("Only older entities are removed")),
            (
                "type",
                enumeration(
                    "foxglove.SceneEntityDeletionType",
                    "What to remove",
                    &[("MATCHING_ID", 0), ("ALL", 1)],
                ),
            ),
            ("id", string("Entity to remove for MATCHING_ID")),
        ],
    );
    object(
        "foxglove.SceneUpdate",
        "An update to the entities of a 3-D scene",
        &[
            ("deletions", array(deletion, "Entities to remove")),
            (
                "entities",
                array(scene_entity(), "Entities to add or replace"),
            ),
        ],
    )
}

fn log() -> Value {
    object(
        "foxglove.Log",
        "A log message",
        &[
            ("timestamp", time("Time of the message")),
            (
                "level",
                enumeration(
                    "foxglove.LogLevel",
                    "Log level",
                    &[
                        ("UNKNOWN", 0),
                        ("DEBUG", 1),
                        ("INFO", 2),
                        ("WARNING", 3),
                        ("ERROR", 4),
                        ("FATAL", 5),
                    ],
                ),
            ),
            ("message", string("Text")),
            ("name", string("Source name")),
            ("file", string("Source file")),
            (
                "line",
                described(json!({ "type": "integer", "minimum": 0 }), "Source line"),
            ),
        ],
    )
}

fn pretty(v: Value) -> String {
    serde_json::to_string_pretty(&v).expect("a JSON value always serialises")
}

macro_rules! foxglove_schema {
    ($ty:ident, $name:literal, $build:expr) => {
        impl FoxgloveSchema for $ty<'_> {
            const SCHEMA_NAME: &'static str = $name;
            fn schema_text() -> &'static str {
                static TEXT: OnceLock<String> = OnceLock::new();
                TEXT.get_or_init(|| pretty($build))
            }
        }
    };
}

foxglove_schema!(
    FrameTransforms,
    "foxglove.FrameTransforms",
    frame_transforms()
);
foxglove_schema!(FrameTransform, "foxglove.FrameTransform", {
    let mut v = frame_transform();
    v["description"] = json!("Pose of a child frame in a parent frame");
    v
});
foxglove_schema!(SceneUpdate, "foxglove.SceneUpdate", scene_update());
foxglove_schema!(SceneEntity, "foxglove.SceneEntity", scene_entity());
foxglove_schema!(Log, "foxglove.Log", log());
