//! The report's pages as HTML text: the index (items, symmetry space, evaluation, stage
//! timings) and one page per item. Self-contained: no script, style or image from outside
//! the report folder, so it opens from `file://` offline.

use std::fmt::Write;

use crate::eval::DatasetSummary;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}\
table{border-collapse:collapse}td,th{padding:3px 8px;border-bottom:1px solid #ddd;\
text-align:right}th{cursor:pointer;background:#f4f4f4}td.l,th.l{text-align:left}\
.bad{color:#b00}.sym{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start;\
border-top:1px solid #ccc;padding:10px 0}img{image-rendering:auto}.num td{text-align:left}\
code{font-size:12px}";

/// Sorts a table by the clicked header (numbers as numbers).
const SORT: &str = "document.querySelectorAll('table.sortable th').forEach((th,i)=>{\
th.onclick=()=>{const t=th.closest('table'),b=t.tBodies[0],r=[...b.rows],\
d=th.dataset.dir=th.dataset.dir==='a'?'d':'a',v=x=>{const s=x.cells[i].dataset.v??\
x.cells[i].textContent,n=parseFloat(s);return isNaN(n)?s:n};r.sort((x,y)=>{const a=v(x),\
c=v(y);return (a>c?1:a<c?-1:0)*(d==='a'?1:-1)});r.forEach(x=>b.appendChild(x))}});";

/// After load, `body[data-images]` says how many of the page's images loaded, of how many
/// (`"13/13"`): what a browser test reads.
const IMAGES_LOADED: &str = "addEventListener('load',()=>{const i=[...document.images];\
document.body.dataset.images=i.filter(x=>x.complete&&x.naturalWidth>0).length+'/'+i.length});";

fn page(title: &str, body: &str, script: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{}</title><style>{STYLE}</style></head><body>\n{body}\n\
         <script>{IMAGES_LOADED}{script}</script></body></html>\n",
        esc(title)
    )
}

/// One row of the index.
#[derive(Clone, Debug, Default)]
pub struct IndexRow {
    /// Item name (its page is `items/<name>.html`).
    pub item: String,
    /// `ok`, or why the item is not drawn.
    pub status: String,
    /// Whether a thumbnail was written (`thumbs/<name>.png`).
    pub thumbnail: bool,
    /// Vertices of the source mesh.
    pub vertices: Option<u64>,
    /// Global and partial symmetries.
    pub kinds: (usize, usize),
    /// Symmetry 0's off-diagonality score and distortion.
    pub symmetry0: Option<(f64, f64)>,
    /// Symmetry 0's mean error against ground truth, when scored.
    pub eval_mean: Option<f64>,
    /// Seconds over the item's nodes, and how many came from checkpoints of how many.
    pub wall_s: f64,
    /// Cache hits and nodes.
    pub hits: (usize, usize),
}

/// A point of the symmetry space: item, symmetry id, kind, score, cluster.
pub type SpacePoint = (String, u64, String, f64, u64);

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The 1-D symmetry space (paper Fig. 3) as an inline SVG: one mark per symmetry at its
/// off-diagonality score, coloured by cluster, globals as circles and partials as bars.
pub fn symmetry_space_svg(points: &[SpacePoint]) -> String {
    const PALETTE: [&str; 8] = [
        "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666",
    ];
    let (w, h, pad) = (760.0, 90.0, 30.0);
    let x = |s: f64| pad + s.clamp(0.0, 1.0) * (w - 2.0 * pad);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         role=\"img\"><line x1=\"{pad}\" y1=\"50\" x2=\"{}\" y2=\"50\" stroke=\"#999\"/>",
        w - pad
    );
    for t in 0..=10 {
        let s = f64::from(t) / 10.0;
        let _ = write!(
            svg,
            "<text x=\"{:.1}\" y=\"80\" font-size=\"10\" text-anchor=\"middle\">{s:.1}</text>",
            x(s)
        );
    }
    for (item, id, kind, score, cluster) in points {
        let c = PALETTE[*cluster as usize % PALETTE.len()];
        let title = format!("<title>{} #{id} ({kind}) {score:.3}</title>", esc(item));
        if kind != "partial" {
            let _ = write!(svg, "<circle cx=\"{:.1}\" cy=\"50\" r=\"5\" fill=\"{c}\" fill-opacity=\"0.7\">{title}</circle>", x(*score));
        } else {
            let _ = write!(
                svg,
                "<rect x=\"{:.1}\" y=\"32\" width=\"2\" height=\"12\" fill=\"{c}\">{title}</rect>",
                x(*score) - 1.0
            );
        }
    }
    svg + "</svg>"
}

/// The mean cumulative error curve of symmetry 0 per dataset (fraction of ground-truth pairs
/// with error ≤ t, for t in 0 … 0.25) as an inline SVG line chart with a legend.
pub fn curves_svg(datasets: &[DatasetSummary]) -> String {
    const PALETTE: [&str; 6] = [
        "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
    ];
    let (w, h, l, b) = (520.0, 300.0, 45.0, 35.0);
    let x = |t: f64| l + t / 0.25 * (w - l - 140.0);
    let y = |f: f64| (h - b) - f.clamp(0.0, 1.0) * (h - b - 10.0);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" role=\"img\">\
         <rect x=\"{l}\" y=\"10\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>",
        x(0.25) - l,
        h - b - 10.0
    );
    for i in 0..=5 {
        let t = 0.05 * f64::from(i);
        let f = 0.2 * f64::from(i);
        let _ = write!(
            svg,
            "<text x=\"{:.1}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{t:.2}</text>\
             <text x=\"{}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{f:.1}</text>",
            x(t),
            h - b + 14.0,
            l - 4.0,
            y(f) + 3.0
        );
    }
    let _ = write!(
        svg,
        "<text x=\"{:.1}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">geodesic error / √area</text>",
        x(0.125),
        h - 4.0
    );
    for (k, d) in datasets.iter().filter(|d| d.scored > 0).enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let pts: Vec<String> = d
            .curve
            .iter()
            .filter(|(t, f)| t.is_finite() && f.is_finite())
            .map(|(t, f)| format!("{:.1},{:.1}", x(*t), y(*f)))
            .collect();
        let _ = write!(
            svg,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" stroke-width=\"2\"/>\
             <text x=\"{:.1}\" y=\"{}\" font-size=\"11\" fill=\"{c}\">{}</text>",
            pts.join(" "),
            x(0.25) + 8.0,
            24.0 + 16.0 * k as f64,
            esc(&d.dataset)
        );
    }
    svg + "</svg>"
}

/// The index page.
pub fn index(
    run: &str,
    rows: &[IndexRow],
    space: &[SpacePoint],
    datasets: &[DatasetSummary],
    stages: &[(String, usize, f64, f64)],
) -> String {
    let mut b = format!(
        "<h1>symflow report</h1><p>Run folder <code>{}</code>: {} items.</p>",
        esc(run),
        rows.len()
    );
    b.push_str(
        "<h2>Items</h2><table class=\"sortable\"><thead><tr><th class=\"l\">item</th><th>view</th>\
         <th>vertices</th><th>global</th><th>partial</th><th>symmetry 0 score</th>\
         <th>distortion</th><th>eval mean error</th><th class=\"l\">status</th><th>wall s</th>\
         <th>cache hits</th></tr></thead><tbody>\n",
    );
    for r in rows {
        let name = esc(&r.item);
        let link = format!("<a href=\"items/{name}.html\">{name}</a>");
        let thumb = if r.thumbnail {
            format!("<img src=\"thumbs/{name}.png\" width=\"96\" height=\"96\" alt=\"{name}\">")
        } else {
            String::new()
        };
        let (score, dist) = r
            .symmetry0
            .map_or((None, None), |(s, d)| (Some(s), Some(d)));
        let status = if r.status == "ok" {
            "ok".to_string()
        } else {
            format!("<span class=\"bad\">{}</span>", esc(&r.status))
        };
        let _ = writeln!(
            b,
            "<tr><td class=\"l\">{link}</td><td>{thumb}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{status}</td><td>{:.2}</td>\
             <td>{} of {}</td></tr>",
            r.vertices.map_or("–".into(), |v| v.to_string()),
            r.kinds.0,
            r.kinds.1,
            num(score, 3),
            num(dist, 4),
            num(r.eval_mean, 4),
            r.wall_s,
            r.hits.0,
            r.hits.1
        );
    }
    b.push_str("</tbody></table>");
    let _ = write!(
        b,
        "<h2>Symmetry space</h2><p>Every symmetry of the batch at its off-diagonality score \
         ⟨W, |C|⟩ / Σ|C| (circles: global, bars: partial), coloured by cluster.</p>{}",
        symmetry_space_svg(space)
    );
    if !datasets.is_empty() {
        b.push_str(
            "<h2>Evaluation</h2><table><thead><tr><th class=\"l\">dataset</th><th>items</th>\
             <th>scored</th><th>mean error</th><th>best mean error</th>\
             <th class=\"l\">failed shapes</th><th class=\"l\">curve (fraction under 0, .05, …, .25)</th>\
             </tr></thead><tbody>",
        );
        for d in datasets {
            let failed: Vec<String> = d
                .failed_shapes
                .iter()
                .map(|(n, f)| format!("{} ({f:.2})", esc(n)))
                .collect();
            let curve: Vec<String> = d
                .curve
                .iter()
                .enumerate()
                .filter(|(i, _)| i % 5 == 0)
                .map(|(_, (_, f))| format!("{f:.2}"))
                .collect();
            let _ = write!(
                b,
                "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td class=\"l\">{}</td><td class=\"l\">{}</td></tr>",
                esc(&d.dataset),
                d.items,
                d.scored,
                num(Some(d.mean_error).filter(|x| x.is_finite()), 4),
                num(Some(d.best_mean_error).filter(|x| x.is_finite()), 4),
                failed.join(", "),
                curve.join(" ")
            );
        }
        b.push_str("</tbody></table>");
        for d in datasets.iter().filter(|d| !d.truth_torn.is_empty()) {
            let items: Vec<String> = d
                .truth_torn
                .iter()
                .map(|(n, t)| format!("{} ({t} pairs)", esc(n)))
                .collect();
            let _ = write!(
                b,
                "<p>{}: the ground truth itself tears at {}; the mean error without those \
                 pairs is {}.</p>",
                esc(&d.dataset),
                items.join(", "),
                num(Some(d.mean_error_untorn).filter(|x| x.is_finite()), 4)
            );
        }
        let _ = write!(
            b,
            "<p>Symmetry 0's mean cumulative error curve per dataset.</p>{}",
            curves_svg(datasets)
        );
    }
    b.push_str(
        "<h2>Stage timings</h2><table class=\"sortable\"><thead><tr><th class=\"l\">node</th>\
         <th>runs</th><th>total s</th><th>mean s</th></tr></thead><tbody>",
    );
    for (node, n, total, mean) in stages {
        let _ = write!(
            b,
            "<tr><td class=\"l\">{}</td><td>{n}</td><td>{total:.3}</td><td>{mean:.3}</td></tr>",
            esc(node)
        );
    }
    b.push_str("</tbody></table>");
    page("symflow report", &b, SORT)
}

/// One symmetry's section of an item page: its renders, heatmap and numbers.
#[derive(Clone, Debug)]
pub struct SymmetrySection {
    /// `symmetries.json`'s entry.
    pub json: serde_json::Value,
    /// Image files (relative to the item page) of the renders.
    pub renders: Vec<String>,
    /// The |C| heatmap file, when there is a functional map.
    pub heatmap: Option<String>,
}

/// An item page; `viewer` is the interactive view's data script, when written.
pub fn item_page(
    name: &str,
    doc: &serde_json::Value,
    sections: &[SymmetrySection],
    error: Option<&str>,
    viewer: Option<&str>,
) -> String {
    let mut b = format!(
        "<p><a href=\"../index.html\">← index</a></p><h1>{}</h1>",
        esc(name)
    );
    if let Some(e) = error {
        let _ = write!(b, "<p class=\"bad\">Not drawn: {}</p>", esc(e));
        return page(name, &b, "");
    }
    let _ = write!(
        b,
        "<p>Source <code>{}</code>, {} vertices ({} processed), {} symmetries. Colours: a point \
         and its image share a colour; grey is outside a partial symmetry's region; black is \
         the fixed set.</p>",
        esc(doc["source"].as_str().unwrap_or("?")),
        doc["n_vertices"],
        doc["n_vertices_processed"],
        sections.len()
    );
    if let Some(v) = viewer {
        let _ = write!(
            b,
            "<h2>Interactive view</h2><p>Drag to rotate, wheel to zoom, click a vertex to see \
             its image under the chosen symmetry.</p><select id=\"sym\"></select> \
             <span id=\"pick\"></span><br><canvas id=\"view\" width=\"640\" height=\"480\" \
             style=\"border:1px solid #ccc\"></canvas><script src=\"{}\"></script>\
             <script src=\"../viewer.js\"></script>",
            esc(v)
        );
    }
    for s in sections {
        let j = &s.json;
        let _ = write!(
            b,
            "<div class=\"sym\" id=\"s{}\"><div><h3>Symmetry {} ({}, {})</h3>",
            j["id"],
            j["id"],
            esc(j["kind"].as_str().unwrap_or("?")),
            esc(j["origin"].as_str().unwrap_or("?"))
        );
        for r in &s.renders {
            let _ = write!(
                b,
                "<img src=\"{}\" width=\"320\" height=\"320\" alt=\"render\"> ",
                esc(r)
            );
        }
        b.push_str("</div>");
        if let Some(h) = &s.heatmap {
            let _ = write!(b, "<div><p>|C|</p><img src=\"{}\" width=\"200\" height=\"200\" alt=\"|C| heatmap\"></div>", esc(h));
        }
        b.push_str("<table class=\"num\">");
        for key in [
            "offdiag_score",
            "distortion",
            "coverage",
            "fixed",
            "support",
            "cluster",
            "k",
        ] {
            let v = &j[key];
            let shown = v.as_f64().map_or(v.to_string(), |x| {
                if x.fract() == 0.0 {
                    format!("{x}")
                } else {
                    format!("{x:.4}")
                }
            });
            let _ = write!(b, "<tr><td>{key}</td><td>{}</td></tr>", esc(&shown));
        }
        let notes: Vec<String> = j["notes"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|n| n.as_str())
            .map(esc)
            .collect();
        let _ = write!(
            b,
            "<tr><td>notes</td><td>{}</td></tr></table></div>",
            notes.join("<br>")
        );
    }
    page(name, &b, "")
}
