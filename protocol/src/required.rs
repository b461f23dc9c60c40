//! The proto2 `required` fields, enforced: prost reads an absent required field as its
//! default (a referee message cut before its `command` would read as HALT), so before
//! prost decodes, this walk checks that every required field of every (sub-)message is
//! present, as the descriptors of this crate's `.proto` files define them.
//!
//! The table is built once, on first use, from [`FILE_DESCRIPTOR_SET`]; the walk itself
//! allocates nothing.

use std::collections::HashMap;
use std::sync::OnceLock;

use prost::Message;
use prost_types::FileDescriptorSet;
use prost_types::field_descriptor_proto::{Label, Type};

use crate::FILE_DESCRIPTOR_SET;

/// Deepest nesting walked; deeper input is left to prost, which refuses it at 100.
const MAX_DEPTH: u32 = 100;
/// Field numbers a presence bitmask covers; every required field of the SSL protocols is
/// below it.
const TRACKED_NUMBERS: u32 = 256;

/// One message type: its required fields and the fields that hold sub-messages.
#[derive(Debug, Default)]
struct Info {
    /// Fully qualified name without the leading dot, e.g. `Referee.TeamInfo`.
    name: String,
    /// `(number, "Message.field")` of each required field.
    required: Vec<(u32, String)>,
    /// `(number, index into the table)` of each field of message type.
    children: Vec<(u32, usize)>,
}

#[derive(Debug, Default)]
struct Table {
    infos: Vec<Info>,
    by_name: HashMap<String, usize>,
}

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        let set = FileDescriptorSet::decode(FILE_DESCRIPTOR_SET)
            .expect("the crate's own descriptor set decodes (built by build.rs)");
        let mut table = Table::default();
        // Pass 1: every message name; pass 2: fields, resolving type names.
        let mut pending = Vec::new();
        for file in &set.file {
            let package = file.package.clone().unwrap_or_default();
            let prefix = if package.is_empty() { String::new() } else { format!("{package}.") };
            let mut stack: Vec<(String, &prost_types::DescriptorProto)> =
                file.message_type.iter().map(|m| (prefix.clone(), m)).collect();
            while let Some((prefix, m)) = stack.pop() {
                let name = format!("{prefix}{}", m.name());
                table.by_name.insert(name.clone(), table.infos.len());
                table.infos.push(Info { name: name.clone(), ..Info::default() });
                pending.push((table.infos.len() - 1, m));
                stack.extend(m.nested_type.iter().map(|n| (format!("{name}."), n)));
            }
        }
        for (index, m) in pending {
            for f in &m.field {
                let number = u32::try_from(f.number()).unwrap_or(0);
                if f.label() == Label::Required {
                    let field = format!("{}.{}", table.infos[index].name, f.name());
                    table.infos[index].required.push((number, field));
                }
                if f.r#type() == Type::Message {
                    let target = f.type_name().trim_start_matches('.');
                    if let Some(&child) = table.by_name.get(target) {
                        table.infos[index].children.push((number, child));
                    }
                }
            }
        }
        table
    })
}

/// A required field the bytes lack: its name, `Message.field`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Missing(pub &'static str);

/// Checks that `bytes`, a message of the type named `message` (as in the `.proto` files,
/// e.g. `Referee`), holds every required field, in every sub-message too. Malformed
/// bytes are not this walk's to judge: it stops there and reports nothing (prost and the
/// element walk do).
pub(crate) fn check(bytes: &[u8], message: &str) -> Result<(), Missing> {
    let table = table();
    match table.by_name.get(message) {
        Some(&index) => walk(table, bytes, index, 0),
        None => Ok(()),
    }
}

fn varint(bytes: &[u8], at: &mut usize) -> Option<u64> {
    let mut value = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *bytes.get(*at)?;
        *at += 1;
        value |= u64::from(b & 0x7f) << shift;
        if b & 0x80 == 0 {
            return Some(value);
        }
    }
    None
}

fn walk(table: &'static Table, bytes: &[u8], index: usize, depth: u32) -> Result<(), Missing> {
    if depth > MAX_DEPTH {
        return Ok(());
    }
    let info = &table.infos[index];
    let mut seen = [0u64; (TRACKED_NUMBERS / 64) as usize];
    let mut at = 0;
    while at < bytes.len() {
        let Some(key) = varint(bytes, &mut at) else { return Ok(()) };
        let (number, wire) = ((key >> 3) as u32, key & 7);
        if number < TRACKED_NUMBERS {
            seen[(number / 64) as usize] |= 1 << (number % 64);
        }
        match wire {
            0 => {
                if varint(bytes, &mut at).is_none() {
                    return Ok(());
                }
            }
            1 => at += 8,
            5 => at += 4,
            2 => {
                let Some(len) = varint(bytes, &mut at) else { return Ok(()) };
                let Some(end) = usize::try_from(len).ok().and_then(|l| at.checked_add(l)) else {
                    return Ok(());
                };
                let Some(payload) = bytes.get(at..end) else { return Ok(()) };
                if let Some(&(_, child)) = info.children.iter().find(|(n, _)| *n == number) {
                    walk(table, payload, child, depth + 1)?;
                }
                at = end;
            }
            // Groups are not used by the SSL protocols; leave them to prost.
            _ => return Ok(()),
        }
    }
    if at > bytes.len() {
        return Ok(());
    }
    for (number, field) in &info.required {
        if *number < TRACKED_NUMBERS && seen[(*number / 64) as usize] & (1 << (number % 64)) == 0 {
            return Err(Missing(field.as_str()));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire;

    #[test]
    fn the_table_knows_the_required_fields_of_the_referee() {
        let t = table();
        let referee = &t.infos[t.by_name["Referee"]];
        let names: Vec<&str> = referee.required.iter().map(|(_, f)| f.as_str()).collect();
        for f in ["Referee.packet_timestamp", "Referee.stage", "Referee.command", "Referee.yellow"]
        {
            assert!(names.contains(&f), "{names:?}");
        }
        assert!(t.by_name.contains_key("Referee.TeamInfo"));
    }

    #[test]
    fn a_message_cut_before_a_required_field_is_missing_it() {
        let referee = wire::Referee::default().encode_to_vec();
        assert_eq!(check(&referee, "Referee"), Ok(()), "prost writes every required field");
        // Cut the message where its `command` (4) begins: everything before it survives.
        let mut at = 0;
        let cut = loop {
            let start = at;
            let key = varint(&referee, &mut at).unwrap();
            if key >> 3 == 4 {
                break start;
            }
            match key & 7 {
                0 => {
                    varint(&referee, &mut at).unwrap();
                }
                2 => {
                    let len = varint(&referee, &mut at).unwrap() as usize;
                    at += len;
                }
                1 => at += 8,
                _ => at += 4,
            }
        };
        assert_eq!(check(&referee[..cut], "Referee"), Err(Missing("Referee.command")));
        // A required field of a sub-message: a team without its name.
        let mut r = wire::Referee::default();
        r.yellow.name = "a".into();
        let bytes = r.encode_to_vec();
        let name_tag = [0x0a, 0x01, b'a'];
        let i = bytes.windows(3).position(|w| w == name_tag).unwrap();
        let mut without = bytes[..i].to_vec();
        without.extend_from_slice(&bytes[i + 3..]);
        // The TeamInfo's length prefix sits right before it; shrink it by 3.
        without[i - 1] -= 3;
        assert_eq!(check(&without, "Referee"), Err(Missing("Referee.TeamInfo.name")));
    }
}
