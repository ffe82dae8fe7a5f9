//! `rigid inspect`: schema, rows, batches, recognised roles (text or JSON on stdout).

use rigid_arrow::{InputFormat, Layout, RecognizeOptions, recognise};

use crate::common::{Ctx, Progress, Res, open, print_out};

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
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

/// `rigid inspect`.
pub fn inspect(ctx: &Ctx, input: &str, json: bool) -> Res<()> {
    let mut reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let format = match reader.format() {
        InputFormat::File => "file",
        InputFormat::Stream => "stream",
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
    let rec = recognise(&schema, &file, &opts);
    let mut out = String::new();
    if json {
        let fields: Vec<String> = schema
            .fields()
            .iter()
            .map(|f| {
                format!(
                    "{{\"name\":{},\"type\":{},\"nullable\":{}}}",
                    json_str(f.name()),
                    json_str(&f.data_type().to_string()),
                    f.is_nullable()
                )
            })
            .collect();
        let roles: Vec<String> = rec
            .roles
            .iter()
            .map(|r| {
                let cols: Vec<String> = r
                    .column_names(&schema)
                    .iter()
                    .map(|c| json_str(c))
                    .collect();
                format!(
                    "{{\"role\":{},\"layout\":{},\"float\":{},\"columns\":[{}]}}",
                    json_str(r.role.name()),
                    json_str(layout_name(r.layout)),
                    json_str(&r.float.data_type().to_string()),
                    cols.join(",")
                )
            })
            .collect();
        let problems: Vec<String> = rec
            .problems
            .iter()
            .map(|p| json_str(&p.to_string()))
            .collect();
        out.push_str(&format!(
            "{{\"file\":{},\"format\":{},\"rows\":{rows},\"batches\":{batches},\
             \"empty_batches\":{empty},\"columns\":[{}],\"roles\":[{}],\"problems\":[{}]}}\n",
            json_str(&file),
            json_str(format),
            fields.join(","),
            roles.join(","),
            problems.join(",")
        ));
    } else {
        out.push_str(&format!(
            "{file}: Arrow IPC {format} format, {rows} rows in {batches} batches"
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
    print_out(&out)
}
