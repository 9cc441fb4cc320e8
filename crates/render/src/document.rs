//! Report documents: a small block model and two renderers.
//!
//! A [`Document`] is a title and a list of [`Block`]s. [`render_markdown`]
//! writes GitHub-flavoured Markdown (figures link to their SVG files);
//! [`render_html`] writes one self-contained HTML5 file: embedded CSS,
//! figures as inline SVG, no external resources, and — when a figure
//! carries its data ([`Block::Figure::interactive`]) — the inlined script
//! of [`crate::interactive`] that makes it zoomable (the static SVG stays
//! as the no-script and print fallback).
//!
//! # Text
//!
//! All text is plain text: both renderers escape whatever their format
//! would otherwise interpret. Paragraphs, bullets, table cells and
//! captions may use two inline markups:
//!
//! * `**bold**` — strong emphasis;
//! * `` `code` `` — inline code (its content is taken literally);
//! * `[text](target)` — a link, where `text` has no `[`, `]` or markup and
//!   `target` is a relative path or an `http(s)://` address without spaces,
//!   quotes, `<`, `>` or parentheses (anything else stays literal text), so
//!   a report can point at a file beside it (another report, `docs/`).
//!
//! An opening marker without a matching closing one is printed literally.
//! Markdown keeps the markers; HTML turns them into `<strong>`/`<code>`.
//!
//! # Numbering and conventions
//!
//! Tables and figures are numbered in order ("Table 1: …", "Figure 1: …")
//! in both renderers. The document title is the level-1 heading;
//! [`Block::Heading`] levels are used as given (clamped to 1–6), so
//! sections normally use level 2. Table columns whose non-empty cells are
//! all numbers are right-aligned. In HTML, a cell whose whole text is a
//! verdict ([`verdict_kind`]: "holds", "does not hold", "holds on one
//! plant", "holds only on …", PASS/FAIL, any case, markup ignored) is
//! styled as one: a coloured badge with an icon, the word kept, so it reads
//! without colour too. Long cells wrap; a table wider than the page
//! scrolls inside its container, under a caption that wraps at the page
//! width; tables of more than eight columns use a smaller type.
//!
//! # Anchors
//!
//! Every heading gets an id from [`slug`] (GitHub's rule: lower case,
//! spaces to `-`, punctuation dropped, repeats suffixed `-1`, `-2`, …), so
//! `#case-1` links the same section in GitHub's Markdown view and in the
//! HTML file. Figures get ids `figure-N`, tables `table-N`.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::interactive;
use crate::plot::Figure;

/// A report: a title and its content.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Document {
    /// Document title (`# title` / `<h1>` and the HTML `<title>`).
    pub title: String,
    /// Content, in order.
    pub blocks: Vec<Block>,
}

/// One piece of report content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Block {
    /// Section heading; `level` 1–6 (out-of-range values are clamped).
    Heading {
        /// Heading level.
        level: u8,
        /// Heading text (plain; no inline markup).
        text: String,
    },
    /// A paragraph with optional inline markup.
    Paragraph(String),
    /// An unordered list; items may use inline markup.
    Bullets(Vec<String>),
    /// A table. Rows shorter than the widest row are padded with empty
    /// cells; cells may use inline markup.
    Table {
        /// Column headers.
        headers: Vec<String>,
        /// Body rows.
        rows: Vec<Vec<String>>,
        /// Optional caption, numbered "Table N".
        caption: Option<String>,
    },
    /// A figure, numbered "Figure N".
    Figure {
        /// Inline SVG markup (e.g. from [`crate::plot::render_svg`]),
        /// embedded in HTML. Trusted input; `<script>` elements are
        /// removed anyway.
        svg: String,
        /// Relative path of the figure file, used by Markdown, e.g.
        /// `"figures/case1.svg"`.
        file: String,
        /// Caption (inline markup allowed).
        caption: String,
        /// The figure model behind `svg`: when given, the HTML report
        /// embeds its (decimated) data and draws it as an interactive
        /// figure (zoom, pan, legend toggle, read-out; see
        /// [`crate::interactive`]). Markdown ignores it.
        interactive: Option<Box<Figure>>,
    },
    /// A summary of verdicts, normally right under the title: one line
    /// per claim with a colour-coded, labelled status, linking to the
    /// section that shows it and optionally to documentation.
    Verdicts(Vec<Verdict>),
    /// A preformatted code/text block, taken literally.
    Code(String),
}

impl Block {
    /// An interactive figure: `figure` rendered as `svg` (static fallback
    /// and Markdown file `file`), its data embedded in HTML.
    pub fn figure(
        figure: &Figure,
        svg: String,
        file: impl Into<String>,
        caption: impl Into<String>,
    ) -> Self {
        Block::Figure {
            svg,
            file: file.into(),
            caption: caption.into(),
            interactive: Some(Box::new(figure.clone())),
        }
    }
}

/// How a claim fared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VerdictStatus {
    /// The claim holds.
    Holds,
    /// The claim does not hold.
    DoesNotHold,
    /// It holds in part; the text says how, e.g. "holds on the linear
    /// plant only".
    Partly(String),
}

impl VerdictStatus {
    /// The label printed with the colour: "holds", "does not hold" or the
    /// `Partly` text.
    pub fn label(&self) -> &str {
        match self {
            VerdictStatus::Holds => "holds",
            VerdictStatus::DoesNotHold => "does not hold",
            VerdictStatus::Partly(t) => t.trim(),
        }
    }

    fn kind(&self) -> VerdictKind {
        match self {
            VerdictStatus::Holds => VerdictKind::Holds,
            VerdictStatus::DoesNotHold => VerdictKind::Fails,
            VerdictStatus::Partly(_) => VerdictKind::Partly,
        }
    }
}

/// One line of a [`Block::Verdicts`] summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// The claim (inline markup allowed).
    pub claim: String,
    /// Its status.
    pub status: VerdictStatus,
    /// Id of the section that shows the evidence, without `#`, usually
    /// `slug(heading text)`; empty for no link.
    pub link_anchor: String,
    /// Optional further reading: a URL or a path relative to the report,
    /// e.g. `"../docs/ERRATA.md"`, linked as "details".
    pub docs: Option<String>,
}

/// The three verdict styles of the HTML renderer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerdictKind {
    /// Green, "✓".
    Holds,
    /// Red, "✗".
    Fails,
    /// Amber, "◐".
    Partly,
}

impl VerdictKind {
    fn class(self) -> &'static str {
        match self {
            VerdictKind::Holds => "v-holds",
            VerdictKind::Fails => "v-fails",
            VerdictKind::Partly => "v-partly",
        }
    }

    fn icon(self) -> &'static str {
        match self {
            VerdictKind::Holds => "\u{2713}",
            VerdictKind::Fails => "\u{2717}",
            VerdictKind::Partly => "\u{25D0}",
        }
    }
}

/// The verdict a table cell's whole text states, if any: "holds"/"pass"
/// → holds; "does not hold"/"fail"/"fails" → fails; "holds on …",
/// "holds only …", "partly …", "partially …" → partly. Case and inline
/// markup are ignored.
pub fn verdict_kind(cell: &str) -> Option<VerdictKind> {
    let t = one_line(&plain_text(cell)).to_lowercase();
    match t.as_str() {
        "holds" | "pass" | "passes" => Some(VerdictKind::Holds),
        "does not hold" | "fail" | "fails" => Some(VerdictKind::Fails),
        _ if ["holds on ", "holds only ", "partly", "partially"]
            .iter()
            .any(|p| t.starts_with(p)) =>
        {
            Some(VerdictKind::Partly)
        }
        _ => None,
    }
}

/// The anchor id of a heading: GitHub's rule (lower case; letters, digits,
/// `-` and `_` kept; spaces become `-`; everything else dropped). Repeated
/// headings get `-1`, `-2`, … in both renderers.
pub fn slug(text: &str) -> String {
    one_line(text)
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// Heading ids in document order, deduplicated like GitHub.
fn heading_ids(doc: &Document) -> Vec<String> {
    let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut out = Vec::new();
    for b in &doc.blocks {
        if let Block::Heading { text, .. } = b {
            let base = slug(text);
            let n = seen.entry(base.clone()).or_insert(0);
            out.push(if *n == 0 { base } else { format!("{base}-{n}") });
            *n += 1;
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Inline markup.

#[derive(Debug, Clone, PartialEq)]
enum Inline<'a> {
    Text(&'a str),
    Code(&'a str),
    Bold(Vec<Inline<'a>>),
    Link { text: &'a str, target: &'a str },
}

/// `[text](target)` at the start of `s`: the text, the target and the
/// length of the whole markup, when both parts are acceptable (module
/// docs).
fn parse_link(s: &str) -> Option<(&str, &str, usize)> {
    let after = s.strip_prefix('[')?;
    let close = after.find(']')?;
    let text = &after[..close];
    let rest = after[close..].strip_prefix("](")?;
    let end = rest.find(')')?;
    let target = &rest[..end];
    let text_ok = !text.trim().is_empty() && !text.contains(['[', '`', '*']);
    let target_ok = !target.is_empty()
        && !target.contains(|c: char| c.is_whitespace() || "\"'<>()[]`|".contains(c))
        && (!target.contains(':')
            || target.starts_with("https://")
            || target.starts_with("http://"));
    (text_ok && target_ok).then_some((text, target, 1 + close + 2 + end + 1))
}

/// Splits `s` into text, `` `code` `` and `**bold**` runs. Code spans
/// are recognised inside bold; bold does not nest.
fn parse_inline(s: &str) -> Vec<Inline<'_>> {
    let mut out = Vec::new();
    let mut rest = s;
    let mut text_start = 0; // offset in `s` of pending plain text
    let mut pos = 0; // offset in `s` of `rest`
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("**")
            && let Some(end) = find_bold_end(after)
            && end > 0
        {
            push_text(&mut out, &s[text_start..pos]);
            out.push(Inline::Bold(parse_code_only(&after[..end])));
            let consumed = 2 + end + 2;
            pos += consumed;
            rest = &rest[consumed..];
            text_start = pos;
            continue;
        }
        if let Some((text, target, consumed)) = parse_link(rest) {
            push_text(&mut out, &s[text_start..pos]);
            out.push(Inline::Link { text, target });
            pos += consumed;
            rest = &rest[consumed..];
            text_start = pos;
            continue;
        }
        if let Some(after) = rest.strip_prefix('`')
            && let Some(end) = after.find('`')
            && end > 0
        {
            push_text(&mut out, &s[text_start..pos]);
            out.push(Inline::Code(&after[..end]));
            let consumed = 1 + end + 1;
            pos += consumed;
            rest = &rest[consumed..];
            text_start = pos;
            continue;
        }
        let c = rest.chars().next().expect("rest is not empty");
        pos += c.len_utf8();
        rest = &rest[c.len_utf8()..];
    }
    push_text(&mut out, &s[text_start..pos]);
    out
}

/// Position of the `**` closing a bold run that starts at `s`, skipping
/// over complete code spans (a `**` inside code does not close bold).
fn find_bold_end(s: &str) -> Option<usize> {
    let mut i = 0;
    while i < s.len() {
        let r = &s[i..];
        if r.starts_with("**") {
            return Some(i);
        }
        if let Some(after) = r.strip_prefix('`')
            && let Some(end) = after.find('`')
        {
            i += end + 2;
            continue;
        }
        i += r.chars().next().map_or(1, char::len_utf8);
    }
    None
}

fn parse_code_only(s: &str) -> Vec<Inline<'_>> {
    parse_inline(s)
        .into_iter()
        .flat_map(|i| match i {
            // Cannot happen (find_bold_end stops at the first `**`), but
            // flatten defensively rather than nest.
            Inline::Bold(inner) => inner,
            other => vec![other],
        })
        .collect()
}

fn push_text<'a>(out: &mut Vec<Inline<'a>>, t: &'a str) {
    if !t.is_empty() {
        out.push(Inline::Text(t));
    }
}

// ---------------------------------------------------------------------------
// Markdown.

/// Renders `doc` as GitHub-flavoured Markdown.
///
/// Figures become `![caption](file)` followed by an italic numbered
/// caption; tables are pipe tables (`|` in cells escaped as `\|`), with
/// the caption as an italic line above.
pub fn render_markdown(doc: &Document) -> String {
    let mut out = String::new();
    let title = one_line(&doc.title);
    if !title.is_empty() {
        let _ = writeln!(out, "# {}\n", md_text(&title, false));
    }
    let mut tables = 0;
    let mut figures = 0;
    for block in &doc.blocks {
        match block {
            Block::Heading { level, text } => {
                let level = (*level).clamp(1, 6) as usize;
                let _ = writeln!(
                    out,
                    "{} {}\n",
                    "#".repeat(level),
                    md_text(&one_line(text), false)
                );
            }
            Block::Paragraph(text) => {
                let _ = writeln!(out, "{}\n", md_block_text(text));
            }
            Block::Bullets(items) => {
                for item in items {
                    let body = md_block_text(item).replace('\n', "\n  ");
                    let _ = writeln!(out, "- {body}");
                }
                out.push('\n');
            }
            Block::Table {
                headers,
                rows,
                caption,
            } => {
                tables += 1;
                if let Some(c) = caption {
                    let _ = writeln!(
                        out,
                        "**Table {tables}:** {}\n",
                        md_inline(&one_line(c), false)
                    );
                }
                md_table(&mut out, headers, rows);
                out.push('\n');
            }
            Block::Figure { file, caption, .. } => {
                figures += 1;
                let caption = one_line(caption);
                let _ = writeln!(
                    out,
                    "![{}]({})\n",
                    md_text(&plain_text(&caption), false),
                    md_url(file)
                );
                let _ = writeln!(
                    out,
                    "**Figure {figures}:** {}\n",
                    md_inline(&caption, false)
                );
            }
            Block::Verdicts(items) => {
                for v in items {
                    let mut line = format!(
                        "- **{}** \u{2014} {}",
                        md_text(v.status.label(), false),
                        md_inline(&one_line(&v.claim), false)
                    );
                    if !v.link_anchor.trim().is_empty() {
                        let _ = write!(line, " ([evidence](#{}))", md_url(&v.link_anchor));
                    }
                    if let Some(d) = &v.docs {
                        let _ = write!(line, " ([details]({}))", md_url(d));
                    }
                    let _ = writeln!(out, "{line}");
                }
                out.push('\n');
            }
            Block::Code(code) => {
                let fence = "`".repeat(longest_run(code, '`').max(2) + 1);
                let _ = writeln!(out, "{fence}\n{}\n{fence}\n", code.trim_end_matches('\n'));
            }
        }
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}

fn md_table(out: &mut String, headers: &[String], rows: &[Vec<String>]) {
    let cols = rows
        .iter()
        .map(Vec::len)
        .chain(std::iter::once(headers.len()))
        .max()
        .unwrap_or(0)
        .max(1);
    let cell = |row: &[String], i: usize| -> String {
        row.get(i)
            .map(|c| md_inline(&one_line(c), true))
            .unwrap_or_default()
    };
    let numeric = numeric_columns(rows, cols);
    let line = |cells: Vec<String>| format!("| {} |", cells.join(" | "));
    let _ = writeln!(
        out,
        "{}",
        line((0..cols).map(|i| cell(headers, i)).collect())
    );
    let _ = writeln!(
        out,
        "{}",
        line(
            (0..cols)
                .map(|i| if numeric[i] { "---:" } else { "---" }.to_string())
                .collect()
        )
    );
    for row in rows {
        let _ = writeln!(out, "{}", line((0..cols).map(|i| cell(row, i)).collect()));
    }
}

/// Escapes plain text for Markdown. `table` additionally escapes `|`.
fn md_text(s: &str, table: bool) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '&' => {
                out.push('\\');
                out.push(c);
            }
            '|' if table => out.push_str("\\|"),
            _ => out.push(c),
        }
    }
    out
}

/// Inline markup for Markdown: text escaped, `**`/`` ` `` kept.
fn md_inline(s: &str, table: bool) -> String {
    fn go(parts: &[Inline], table: bool, out: &mut String) {
        for p in parts {
            match p {
                Inline::Text(t) => out.push_str(&md_text(t, table)),
                Inline::Code(c) => {
                    out.push('`');
                    if table {
                        out.push_str(&c.replace('|', "\\|"));
                    } else {
                        out.push_str(c);
                    }
                    out.push('`');
                }
                Inline::Bold(inner) => {
                    out.push_str("**");
                    go(inner, table, out);
                    out.push_str("**");
                }
                Inline::Link { text, target } => {
                    let _ = write!(out, "[{}]({target})", md_text(text, table));
                }
            }
        }
    }
    let mut out = String::new();
    go(&parse_inline(s), table, &mut out);
    out
}

/// A multi-line paragraph/bullet: each line is escaped, and a line that
/// Markdown would read as a heading, list item, rule or setext underline
/// is guarded with a backslash escape.
fn md_block_text(s: &str) -> String {
    s.trim()
        .lines()
        .map(|line| {
            let line = line.trim();
            let escaped = md_inline(line, false);
            if line.starts_with(['#', '-', '+', '=', '~']) {
                return format!("\\{escaped}");
            }
            // "1." / "1)" starts an ordered list: escape the delimiter
            // (a backslash before a digit is not an escape).
            let digits = line.chars().take_while(char::is_ascii_digit).count();
            if digits > 0 && line[digits..].starts_with(['.', ')']) {
                return format!("{}\\{}", &escaped[..digits], &escaped[digits..]);
            }
            escaped
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The text of inline markup without its markers (for alt text and
/// ARIA labels).
fn plain_text(s: &str) -> String {
    fn go(parts: &[Inline], out: &mut String) {
        for p in parts {
            match p {
                Inline::Text(t) | Inline::Code(t) | Inline::Link { text: t, .. } => out.push_str(t),
                Inline::Bold(inner) => go(inner, out),
            }
        }
    }
    let mut out = String::new();
    go(&parse_inline(s), &mut out);
    out
}

/// Percent-encodes the characters that would end or break a link target.
fn md_url(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.trim().chars() {
        match c {
            ' ' => out.push_str("%20"),
            '(' => out.push_str("%28"),
            ')' => out.push_str("%29"),
            '<' => out.push_str("%3C"),
            '>' => out.push_str("%3E"),
            '\\' => out.push('/'),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

fn longest_run(s: &str, ch: char) -> usize {
    let (mut best, mut cur) = (0, 0);
    for c in s.chars() {
        if c == ch {
            cur += 1;
            best = best.max(cur);
        } else {
            cur = 0;
        }
    }
    best
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// For each column: every non-empty cell is a number (optionally with a
/// trailing `%`), and at least one cell is non-empty.
fn numeric_columns(rows: &[Vec<String>], cols: usize) -> Vec<bool> {
    (0..cols)
        .map(|i| {
            let mut any = false;
            let all = rows.iter().all(|r| match r.get(i).map(|c| c.trim()) {
                None | Some("") => true,
                Some(c) => {
                    any = true;
                    let c = c.strip_suffix('%').unwrap_or(c).trim();
                    let c = c.replace('\u{2212}', "-");
                    c.parse::<f64>().is_ok() || matches!(c.as_str(), "-" | "—" | "n/a")
                }
            });
            all && any
        })
        .collect()
}

// ---------------------------------------------------------------------------
// HTML.

/// Escapes text for HTML element content and quoted attribute values.
fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + s.len() / 8);
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

fn html_inline(s: &str) -> String {
    fn go(parts: &[Inline], out: &mut String) {
        for p in parts {
            match p {
                Inline::Text(t) => out.push_str(&html_escape(t)),
                Inline::Code(c) => {
                    let _ = write!(out, "<code>{}</code>", html_escape(c));
                }
                Inline::Bold(inner) => {
                    out.push_str("<strong>");
                    go(inner, out);
                    out.push_str("</strong>");
                }
                Inline::Link { text, target } => {
                    let _ = write!(
                        out,
                        "<a href=\"{}\">{}</a>",
                        html_escape(target),
                        html_escape(text)
                    );
                }
            }
        }
    }
    let mut out = String::new();
    go(&parse_inline(s), &mut out);
    out
}

const CSS: &str = r#"
:root { color-scheme: light; }
* { box-sizing: border-box; }
body {
  margin: 0; padding: 2rem 1.25rem 4rem;
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Noto Sans", "DejaVu Sans", "Helvetica Neue", Arial, sans-serif;
  font-size: 1.0625rem; line-height: 1.6; color: #1f2328; background: #fff;
}
main { max-width: 72rem; margin: 0 auto; }
h1, h2, h3, h4, h5, h6 { line-height: 1.25; margin: 2rem 0 0.75rem; font-weight: 650; }
h1 { font-size: 2rem; margin-top: 0; padding-bottom: 0.4rem; border-bottom: 2px solid #d0d7de; }
h2 { font-size: 1.5rem; padding-bottom: 0.25rem; border-bottom: 1px solid #d8dee4; }
h3 { font-size: 1.25rem; }
h4, h5, h6 { font-size: 1.05rem; }
h1[id], h2[id], h3[id], h4[id], h5[id], h6[id] { scroll-margin-top: 1rem; }
.anchor { float: left; margin-left: -1.1em; width: 1.1em; color: #8c959f; text-decoration: none; visibility: hidden; font-weight: 400; }
h2:hover .anchor, h3:hover .anchor, h4:hover .anchor, .anchor:focus { visibility: visible; }
a { color: #0969da; }
p, ul { margin: 0 0 1rem; }
li + li { margin-top: 0.25rem; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, "DejaVu Sans Mono", "Liberation Mono", monospace; font-size: 0.9em; }
code { background: #f3f4f6; padding: 0.1em 0.35em; border-radius: 4px; }
pre { background: #f6f8fa; border: 1px solid #d8dee4; border-radius: 6px; padding: 0.85rem 1rem; overflow-x: auto; line-height: 1.45; }
pre code { background: none; padding: 0; font-size: inherit; }
.table-wrap { max-width: 100%; margin: 0 0 1.5rem; }
.table-caption { font-weight: 600; margin: 0 0 0.4rem; font-size: 0.95rem; }
.table-scroll { overflow-x: auto; max-width: 100%; padding: 1px; }
table { border-collapse: collapse; margin: 0; font-variant-numeric: tabular-nums; font-size: 0.95rem; }
table.wide { font-size: 0.82rem; }
th, td { border: 1px solid #c9d1d9; padding: 0.35rem 0.6rem; text-align: left; vertical-align: top; max-width: 24rem; overflow-wrap: break-word; }
table.wide th, table.wide td { padding: 0.3rem 0.4rem; }
td.num { white-space: nowrap; }
thead th { background: #eef1f4; border-bottom: 2px solid #8c959f; }
tbody tr:nth-child(even) { background: #f6f8fa; }
th.num, td.num { text-align: right; }
.verdict { display: inline-block; padding: 0.05rem 0.45rem; border-radius: 4px; border: 1px solid; font-weight: 700; font-size: 0.9em; white-space: nowrap; }
.v-holds { color: #116329; background: #dafbe1; border-color: #4ac26b; }
.v-fails { color: #a40e26; background: #ffebe9; border-color: #ff8182; }
.v-partly { color: #7d4e00; background: #fff8c5; border-color: #d4a72c; white-space: normal; }
.verdicts { border: 1px solid #d0d7de; border-radius: 8px; padding: 0.75rem 1rem; margin: 0 0 1.5rem; background: #f6f8fa; }
.verdicts ul { list-style: none; margin: 0; padding: 0; }
.verdicts li { margin: 0.3rem 0; }
.verdicts .more { font-size: 0.9em; margin-left: 0.3rem; }
figure { margin: 1.5rem 0 2rem; }
figure svg { display: block; width: 100%; height: auto; max-width: 100%; }
figcaption { margin-top: 0.5rem; font-size: 0.95rem; color: #57606a; text-align: center; }
.label { font-weight: 600; color: #1f2328; }
.missing { color: #a40e26; font-style: italic; }
@media print {
  @page { margin: 15mm; }
  body { padding: 0; font-size: 10pt; }
  main { max-width: none; }
  figure, table, pre, .verdicts { break-inside: avoid; }
  h1, h2, h3 { break-after: avoid; }
  .table-scroll { overflow: visible; }
  th, td { max-width: none; }
  .anchor { display: none; }
  a { color: inherit; text-decoration: none; }
  .verdict, thead th, tbody tr:nth-child(even) { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
"#;

/// Renders `doc` as one self-contained HTML5 file.
///
/// The file has a doctype, UTF-8 charset, viewport and title, embedded
/// CSS (screen and print), and no external resources. Figures are the
/// inline SVG with its XML declaration/doctype removed and its fixed
/// `width`/`height` replaced by a `viewBox` and `width="100%"`, so it
/// scales to the page. If any figure has [`Block::Figure::interactive`]
/// data, the page ends with the inlined [`interactive::SCRIPT`] (the only
/// script on the page); otherwise it has no script at all. The output is
/// a pure function of `doc`.
pub fn render_html(doc: &Document) -> String {
    let title = one_line(&doc.title);
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(
        out,
        "<title>{}</title>",
        html_escape(if title.is_empty() { "Report" } else { &title })
    );
    let interactive = doc.blocks.iter().any(|b| {
        matches!(
            b,
            Block::Figure {
                interactive: Some(_),
                ..
            }
        )
    });
    let _ = write!(out, "<style>{CSS}");
    if interactive {
        out.push_str(interactive::CSS);
    }
    out.push_str("</style>\n</head>\n<body>\n<main>\n");
    if !title.is_empty() {
        let _ = writeln!(out, "<h1>{}</h1>", html_escape(&title));
    }
    let ids = heading_ids(doc);
    let mut headings = 0;
    let mut tables = 0;
    let mut figures = 0;
    for block in &doc.blocks {
        match block {
            Block::Heading { level, text } => {
                let level = (*level).clamp(1, 6);
                let id = &ids[headings];
                headings += 1;
                let _ = writeln!(
                    out,
                    "<h{level} id=\"{}\"><a class=\"anchor\" href=\"#{0}\" aria-hidden=\"true\">#</a>{}</h{level}>",
                    html_escape(id),
                    html_escape(&one_line(text))
                );
            }
            Block::Paragraph(text) => {
                let _ = writeln!(out, "<p>{}</p>", html_inline(text.trim()));
            }
            Block::Bullets(items) => {
                out.push_str("<ul>\n");
                for item in items {
                    let _ = writeln!(out, "<li>{}</li>", html_inline(item.trim()));
                }
                out.push_str("</ul>\n");
            }
            Block::Table {
                headers,
                rows,
                caption,
            } => {
                tables += 1;
                html_table(&mut out, tables, headers, rows, caption.as_deref());
            }
            Block::Figure {
                svg,
                caption,
                file,
                interactive,
            } => {
                figures += 1;
                let caption = one_line(caption);
                let class = if interactive.is_some() {
                    " class=\"qf\""
                } else {
                    ""
                };
                let _ = writeln!(out, "<figure id=\"figure-{figures}\"{class}>");
                match inline_svg(svg, &plain_text(&caption)) {
                    Some(svg) => {
                        let _ = writeln!(out, "<div class=\"qf-static\">{svg}</div>");
                    }
                    None => {
                        let _ = writeln!(
                            out,
                            "<p class=\"missing\">Figure not embedded (no SVG markup); file: <code>{}</code></p>",
                            html_escape(file)
                        );
                    }
                }
                if let Some(fig) = interactive {
                    let _ = writeln!(
                        out,
                        "<script type=\"application/json\" class=\"qf-data\">{}</script>",
                        interactive::figure_json(fig)
                    );
                }
                let _ = writeln!(
                    out,
                    "<figcaption><span class=\"label\">Figure {figures}:</span> {}</figcaption>\n</figure>",
                    html_inline(&caption)
                );
            }
            Block::Verdicts(items) => html_verdicts(&mut out, items),
            Block::Code(code) => {
                let _ = writeln!(
                    out,
                    "<pre><code>{}</code></pre>",
                    html_escape(code.trim_end_matches('\n'))
                );
            }
        }
    }
    out.push_str("</main>\n");
    if interactive {
        let _ = writeln!(out, "<script>\n{}</script>", interactive::SCRIPT);
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// A colour-coded status badge; the icon and the words carry the meaning
/// without colour.
fn verdict_badge(kind: VerdictKind, label: &str) -> String {
    format!(
        "<span class=\"verdict {}\"><span aria-hidden=\"true\">{}</span> {}</span>",
        kind.class(),
        kind.icon(),
        html_inline(label)
    )
}

fn html_verdicts(out: &mut String, items: &[Verdict]) {
    out.push_str("<section class=\"verdicts\" aria-label=\"Summary of verdicts\">\n<ul>\n");
    for v in items {
        let _ = write!(
            out,
            "<li>{} <span class=\"claim\">{}</span>",
            verdict_badge(v.status.kind(), v.status.label()),
            html_inline(&one_line(&v.claim))
        );
        let anchor = v.link_anchor.trim().trim_start_matches('#');
        if !anchor.is_empty() {
            let _ = write!(
                out,
                " <a class=\"more\" href=\"#{}\">evidence</a>",
                html_escape(anchor)
            );
        }
        if let Some(d) = &v.docs {
            let _ = write!(
                out,
                " <a class=\"more\" href=\"{}\">details</a>",
                html_escape(d.trim())
            );
        }
        out.push_str("</li>\n");
    }
    out.push_str("</ul>\n</section>\n");
}

/// Tables with more columns than this are set in a smaller type, so the
/// widest report tables (15 columns) fit a 1280 px window.
const WIDE_TABLE: usize = 8;

fn html_table(
    out: &mut String,
    number: usize,
    headers: &[String],
    rows: &[Vec<String>],
    caption: Option<&str>,
) {
    let cols = rows
        .iter()
        .map(Vec::len)
        .chain(std::iter::once(headers.len()))
        .max()
        .unwrap_or(0)
        .max(1);
    let numeric = numeric_columns(rows, cols);
    // The caption sits outside the scrolling box, so it wraps at the page
    // width even when the table scrolls.
    let _ = writeln!(out, "<div class=\"table-wrap\" id=\"table-{number}\">");
    if let Some(c) = caption {
        let _ = writeln!(
            out,
            "<p class=\"table-caption\"><span class=\"label\">Table {number}:</span> {}</p>",
            html_inline(&one_line(c))
        );
    }
    let class = if cols > WIDE_TABLE {
        " class=\"wide\""
    } else {
        ""
    };
    let _ = write!(out, "<div class=\"table-scroll\">\n<table{class}>\n");
    if !headers.is_empty() {
        out.push_str("<thead>\n<tr>");
        for (i, &num) in numeric.iter().enumerate() {
            let text = headers.get(i).map(String::as_str).unwrap_or("");
            let class = if num { " class=\"num\"" } else { "" };
            let _ = write!(
                out,
                "<th scope=\"col\"{class}>{}</th>",
                html_inline(&one_line(text))
            );
        }
        out.push_str("</tr>\n</thead>\n");
    }
    out.push_str("<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for (i, &num) in numeric.iter().enumerate() {
            let text = one_line(row.get(i).map(String::as_str).unwrap_or(""));
            let class = if num { " class=\"num\"" } else { "" };
            match verdict_kind(&text) {
                Some(kind) => {
                    let _ = write!(
                        out,
                        "<td{class}>{}</td>",
                        verdict_badge(kind, &plain_text(&text))
                    );
                }
                None => {
                    let _ = write!(out, "<td{class}>{}</td>", html_inline(&text));
                }
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n</div>\n</div>\n");
}

/// Prepares SVG markup for inlining into HTML: drops everything before the
/// `<svg` element (XML declaration, doctype, comments), removes `<script>`
/// elements, and makes the root scale (viewBox, `width="100%"`, no fixed
/// height). Returns `None` if there is no `<svg` element.
fn inline_svg(svg: &str, label: &str) -> Option<String> {
    let start = find_ascii_ci(svg, "<svg")?;
    let body = strip_scripts(&svg[start..]);
    let tag_end = tag_end(&body)?;
    let open = &body[..tag_end]; // "<svg ... " without the closing '>'
    let self_closing = open.ends_with('/');
    let open = open.trim_end_matches('/');
    let attrs = parse_attributes(&open[4..]);
    let get = |name: &str| {
        attrs
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    };
    let mut tag = String::from("<svg");
    for (k, v) in &attrs {
        let lower = k.to_ascii_lowercase();
        if matches!(lower.as_str(), "width" | "height" | "role" | "aria-label") {
            continue;
        }
        let _ = write!(tag, " {k}=\"{}\"", v.replace('"', "&quot;"));
    }
    if get("viewBox").is_none() {
        let num = |v: Option<&str>| {
            v.map(|s| s.trim().trim_end_matches("px").trim())
                .and_then(|s| s.parse::<f64>().ok())
        };
        if let (Some(w), Some(h)) = (num(get("width")), num(get("height"))) {
            let _ = write!(tag, " viewBox=\"0 0 {w} {h}\"");
        }
    }
    let _ = write!(
        tag,
        " width=\"100%\" role=\"img\" aria-label=\"{}\"",
        html_escape(label)
    );
    if self_closing {
        tag.push_str("/>");
    } else {
        tag.push('>');
    }
    // Keep everything after the root tag, up to and including </svg>.
    let rest = &body[tag_end + 1..];
    let rest = match rfind_ascii_ci(rest, "</svg>") {
        Some(i) => &rest[..i + "</svg>".len()],
        None => rest,
    };
    Some(format!("{tag}{}", rest.trim_end()))
}

/// Index of the `>` that ends the tag starting at `s[0]`, honouring quotes.
fn tag_end(s: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '>') => return Some(i),
            _ => {}
        }
    }
    None
}

/// `name="value"` pairs of a tag's attribute list (values kept as written,
/// i.e. still entity-escaped).
fn parse_attributes(s: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut chars = s.char_indices().peekable();
    while let Some(&(i, c)) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
            continue;
        }
        let start = i;
        let mut end = s.len();
        while let Some(&(j, c)) = chars.peek() {
            if c == '=' || c.is_whitespace() {
                end = j;
                break;
            }
            chars.next();
        }
        let name = s[start..end].to_string();
        while chars.peek().is_some_and(|&(_, c)| c.is_whitespace()) {
            chars.next();
        }
        let mut value = String::new();
        if chars.peek().is_some_and(|&(_, c)| c == '=') {
            chars.next();
            while chars.peek().is_some_and(|&(_, c)| c.is_whitespace()) {
                chars.next();
            }
            match chars.peek().map(|&(_, c)| c) {
                Some(q @ ('"' | '\'')) => {
                    chars.next();
                    for (_, c) in chars.by_ref() {
                        if c == q {
                            break;
                        }
                        value.push(c);
                    }
                }
                _ => {
                    while let Some(&(_, c)) = chars.peek() {
                        if c.is_whitespace() {
                            break;
                        }
                        value.push(c);
                        chars.next();
                    }
                }
            }
        }
        if !name.is_empty() {
            out.push((name, value));
        }
    }
    out
}

fn strip_scripts(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = find_ascii_ci(rest, "<script") {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        rest = match find_ascii_ci(rest, "</script") {
            Some(j) => match rest[j..].find('>') {
                Some(k) => &rest[j + k + 1..],
                None => "",
            },
            None => "",
        };
    }
    out.push_str(rest);
    out
}

fn find_ascii_ci(hay: &str, needle: &str) -> Option<usize> {
    let (h, n) = (hay.as_bytes(), needle.as_bytes());
    (0..=h.len().checked_sub(n.len())?).find(|&i| h[i..i + n.len()].eq_ignore_ascii_case(n))
}

fn rfind_ascii_ci(hay: &str, needle: &str) -> Option<usize> {
    let (h, n) = (hay.as_bytes(), needle.as_bytes());
    (0..=h.len().checked_sub(n.len())?)
        .rev()
        .find(|&i| h[i..i + n.len()].eq_ignore_ascii_case(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_markup_is_parsed() {
        assert_eq!(
            parse_inline("a **b `c` d** `e*f` g"),
            vec![
                Inline::Text("a "),
                Inline::Bold(vec![
                    Inline::Text("b "),
                    Inline::Code("c"),
                    Inline::Text(" d")
                ]),
                Inline::Text(" "),
                Inline::Code("e*f"),
                Inline::Text(" g"),
            ]
        );
        // Unmatched markers are literal text.
        assert_eq!(parse_inline("2 ** 3 `x"), vec![Inline::Text("2 ** 3 `x")]);
        assert_eq!(parse_inline("****"), vec![Inline::Text("****")]);
        // Links: a relative path or http(s); anything else is text.
        assert_eq!(
            parse_inline("see [the report](../compare/report.html)."),
            vec![
                Inline::Text("see "),
                Inline::Link {
                    text: "the report",
                    target: "../compare/report.html"
                },
                Inline::Text("."),
            ]
        );
        for literal in [
            "[0, 3.7] (n = 100)",
            "[a](javascript:alert(1))",
            "[a](b c)",
            "[a](\"x)",
            "[](x)",
            "[a **b**](x)",
        ] {
            assert!(
                parse_inline(literal)
                    .iter()
                    .all(|i| !matches!(i, Inline::Link { .. })),
                "{literal}"
            );
        }
        assert_eq!(
            parse_inline("**a `**` b**"),
            vec![Inline::Bold(vec![
                Inline::Text("a "),
                Inline::Code("**"),
                Inline::Text(" b")
            ])]
        );
    }

    #[test]
    fn links_render_in_both_formats() {
        assert_eq!(
            md_inline("[a_b](../x/report.html)", false),
            "[a\\_b](../x/report.html)"
        );
        assert_eq!(
            html_inline("[a<b](../x/report.html?q=1&r=2)"),
            "<a href=\"../x/report.html?q=1&amp;r=2\">a&lt;b</a>"
        );
        assert_eq!(plain_text("[a](b)"), "a");
    }

    #[test]
    fn markdown_escapes_but_keeps_inline_markup() {
        assert_eq!(
            md_inline("**ok** a_b <x> `a|b`", false),
            "**ok** a\\_b \\<x\\> `a|b`"
        );
        assert_eq!(md_inline("a|b `c|d`", true), "a\\|b `c\\|d`");
        assert_eq!(
            md_block_text("12. not a list\n# nor a heading\n3 apples"),
            "12\\. not a list\n\\# nor a heading\n3 apples"
        );
        assert_eq!(plain_text("**a** `b` c"), "a b c");
    }

    #[test]
    fn html_converts_inline_markup_after_escaping() {
        assert_eq!(
            html_inline("**<b>** & `<i>`"),
            "<strong>&lt;b&gt;</strong> &amp; <code>&lt;i&gt;</code>"
        );
    }

    #[test]
    fn svg_is_made_scalable() {
        let svg = "<?xml version=\"1.0\"?>\n<!-- c -->\n<svg width=\"640\" height=\"480\" xmlns=\"http://www.w3.org/2000/svg\"><script>x()</script><rect/></svg>\n";
        let out = inline_svg(svg, "a \"cap\"").unwrap();
        assert!(out.starts_with(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 640 480\" width=\"100%\""
        ));
        assert!(out.contains("aria-label=\"a &quot;cap&quot;\""));
        assert!(!out.contains("<?xml") && !out.contains("script") && !out.contains("height="));
        assert!(out.ends_with("<rect/></svg>"));
        assert!(inline_svg("not svg", "").is_none());
    }

    #[test]
    fn numeric_columns_are_detected() {
        let rows = vec![
            vec!["PID".to_string(), "1.5".to_string(), "12 %".to_string()],
            vec![
                "LQR".to_string(),
                "\u{2212}0.25".to_string(),
                "".to_string(),
            ],
        ];
        assert_eq!(numeric_columns(&rows, 3), vec![false, true, true]);
    }
}
