//! Reading the JSON contracts with errors that name the JSON path, line and column.

use serde::de::DeserializeOwned;

use crate::error::InputError;

/// Parses `text` as a `T`; on failure the error names the JSON path (e.g.
/// `vehicles[0].velocity.speed_kmh`), the line and column, and what was expected.
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, InputError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let r: Result<T, _> = serde_path_to_error::deserialize(de);
    r.map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        // `?` stands for a place the parser never reached (the text ended there): the path up
        // to it is where the text is cut, and the message says where.
        let path = path.trim_end_matches('?').trim_end_matches('.');
        let path = if path.is_empty() { String::new() } else { path.to_string() };
        let msg = inner.to_string();
        InputError::new(path, msg)
    })
}

/// Reads a scenario and checks its values.
pub fn parse_scenario(text: &str) -> Result<crate::Scenario, Vec<InputError>> {
    let s: crate::Scenario = parse(text).map_err(|e| vec![e])?;
    crate::scenario::validate(&s)?;
    Ok(s)
}
