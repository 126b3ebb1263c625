//! Every enum's names are written once: its variants, under one case rule that serde (files,
//! JSON), `Display`, `FromStr` and `as_str` all derive from. This checks that they agree
//! for every variant and that a name reads back as its variant.

use std::fmt::Debug;
use std::str::FromStr;

fn names_agree<T>()
where
    T: strum::VariantArray
        + serde::Serialize
        + serde::de::DeserializeOwned
        + FromStr
        + Debug
        + PartialEq
        + Copy
        + std::fmt::Display,
    <T as FromStr>::Err: Debug,
    &'static str: From<T>,
{
    for &v in T::VARIANTS {
        let name: &'static str = v.into();
        assert_eq!(
            serde_json::to_string(&v).unwrap(),
            format!("\"{name}\""),
            "{v:?}"
        );
        assert_eq!(
            serde_json::from_str::<T>(&format!("\"{name}\"")).unwrap(),
            v
        );
        assert_eq!(v.to_string(), name);
        assert_eq!(name.parse::<T>().unwrap(), v);
    }
}

#[test]
fn serde_display_and_from_str_agree_on_every_name() {
    names_agree::<optimiser::station::IkPolicy>();
    names_agree::<optimiser::station::HumanIkMethod>();
    names_agree::<optimiser::workspace::Redundancy>();
    names_agree::<optimiser::workspace::Axis>();
    names_agree::<optimiser::layout::scenario::CheckMode>();
}
