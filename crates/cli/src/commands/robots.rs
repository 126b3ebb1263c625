//! `rehab-layout robots`: the presets.

use crate::error::CliResult;
use kinematics::preset;
use serde::Serialize;

#[derive(Serialize)]
struct Row {
    name: String,
    dof: usize,
    dh: &'static str,
    source: String,
}

/// Lists the presets (and the patient's arm) with DOF, DH kind and source.
pub(crate) fn run(json: bool) -> CliResult<()> {
    let mut rows: Vec<Row> = preset::all()?
        .into_iter()
        .map(|p| Row {
            dof: p.chain.dof(),
            dh: p.convention.as_str(),
            source: p.source,
            name: p.name,
        })
        .collect();
    rows.push(Row {
        name: "human".into(),
        dof: 7,
        dh: "standard",
        source:
            "thesis upper_limb_7Dof (7 DOF), segment lengths scaled from --height (thesis Table 5)"
                .into(),
    });
    if json {
        crate::output::print_json(&rows)?;
    } else {
        println!("{:<12} {:>3}  {:<8}  source", "name", "dof", "dh");
        for r in rows {
            println!("{:<12} {:>3}  {:<8}  {}", r.name, r.dof, r.dh, r.source);
        }
    }
    Ok(())
}
