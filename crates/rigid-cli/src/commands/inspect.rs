//! `rigid inspect`: schema, rows, batches, recognised roles and the problems of the roles that
//! are present but unusable or only partly present (text or JSON on stdout).

use rigid_arrow::{
    Error as ArrowError, InputFormat, Layout, RecognizeOptions, Role, find_role, recognise,
};
use serde::Serialize;

use crate::common::{CliError, Ctx, Progress, Res, open, print_out};

/// A column as `--json` writes it.
#[derive(Serialize)]
struct JsonField {
    name: String,
    #[serde(rename = "type")]
    data_type: String,
    nullable: bool,
}

/// A recognised role as `--json` writes it.
#[derive(Serialize)]
struct JsonRole {
    role: &'static str,
    layout: &'static str,
    float: String,
    columns: Vec<String>,
}

/// The `--json` object, keys in this order (serialised by serde_json: every string escaped).
#[derive(Serialize)]
struct JsonInspect {
    file: String,
    format: &'static str,
    rows: u64,
    batches: u64,
    empty_batches: u64,
    columns: Vec<JsonField>,
    roles: Vec<JsonRole>,
    problems: Vec<String>,
}

fn layout_name(l: Layout) -> &'static str {
    match l {
        Layout::Flat => "flat",
        Layout::UpperCase => "upper-case",
        Layout::FixedSizeList => "fixed-size-list",
        Layout::Struct => "struct",
        Layout::Tensor => "fixed-shape-tensor",
    }
}

/// `rigid inspect`: the report on stdout, as text or (`json`) as one line of JSON.
pub fn inspect(ctx: &Ctx, input: &str, json: bool) -> Res<()> {
    print_out(&report(ctx, input, json)?)
}

/// The report of `rigid inspect` on `input`: text, or (`json`) the `--json` object and a
/// newline.
pub fn report(ctx: &Ctx, input: &str, json: bool) -> Res<String> {
    let mut reader = open(ctx, input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let title = reader.format().name();
    let format = match reader.format() {
        InputFormat::File => "file",
        InputFormat::Stream => "stream",
        InputFormat::Parquet => "parquet",
        InputFormat::Las => "las",
        InputFormat::Laz => "laz",
        InputFormat::Tum => "tum",
        InputFormat::Kitti => "kitti",
    };
    let (mut rows, mut batches, mut empty) = (0u64, 0u64, 0u64);
    let mut progress = Progress::for_reader(ctx, "reading", &reader);
    while let Some(b) = reader.next_batch()? {
        rows += b.batch.num_rows() as u64;
        batches += 1;
        empty += u64::from(b.batch.num_rows() == 0);
        progress.add(b.batch.num_rows() as u64);
    }
    drop(progress);
    let opts = RecognizeOptions {
        weight_column: None,
        ..ctx.recognize.clone()
    };
    let mut rec = recognise(&schema, &file, &opts);
    // A role only partly present (`x, y` without `z`, `qw, qx, qy` without `qz`) is not a
    // role, but it is not nothing either: report it as a problem, not as silence.
    for role in Role::ALL {
        if rec.get(role).is_some() {
            continue;
        }
        if let Err(e @ ArrowError::MissingColumn { .. }) = find_role(&schema, &file, role, &opts) {
            let msg = e.to_string();
            if !rec.problems.iter().any(|p| p.to_string() == msg) {
                rec.problems.push(e);
            }
        }
    }
    let mut out = String::new();
    if json {
        let doc = JsonInspect {
            file: file.clone(),
            format,
            rows,
            batches,
            empty_batches: empty,
            columns: schema
                .fields()
                .iter()
                .map(|f| JsonField {
                    name: f.name().clone(),
                    data_type: f.data_type().to_string(),
                    nullable: f.is_nullable(),
                })
                .collect(),
            roles: rec
                .roles
                .iter()
                .map(|r| JsonRole {
                    role: r.role.name(),
                    layout: layout_name(r.layout),
                    float: r.float.data_type().to_string(),
                    columns: r.column_names(&schema),
                })
                .collect(),
            problems: rec.problems.iter().map(ToString::to_string).collect(),
        };
        let text = serde_json::to_string(&doc)
            .map_err(|e| CliError::data(format!("{file}: cannot write JSON: {e}")))?;
        out.push_str(&text);
        out.push('\n');
    } else {
        out.push_str(&format!(
            "{file}: {title} format, {rows} rows in {batches} batches"
        ));
        if empty > 0 {
            out.push_str(&format!(" ({empty} empty)"));
        }
        out.push_str("\ncolumns:\n");
        for f in schema.fields() {
            let null = if f.is_nullable() { ", nullable" } else { "" };
            out.push_str(&format!("  {}: {}{null}\n", f.name(), f.data_type()));
        }
        out.push_str("roles:\n");
        if rec.roles.is_empty() {
            out.push_str("  (none recognised)\n");
        }
        for r in &rec.roles {
            out.push_str(&format!(
                "  {}: {} ({}, {})\n",
                r.role.name(),
                r.column_names(&schema).join(", "),
                layout_name(r.layout),
                r.float.data_type()
            ));
        }
        for p in &rec.problems {
            out.push_str(&format!("  problem: {p}\n"));
        }
    }
    Ok(out)
}
