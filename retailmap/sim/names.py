"""Word lists for generated catalogs: department names, product kinds (sizes and variant names), brand syllables.

Plain data, no logic. A department's *kind* sets the physical size range of its packs and the words its
product variants are named with (a medicine family varies by strength, a soda family by flavour).
"""

from __future__ import annotations

from typing import NamedTuple


class ProductKind(NamedTuple):
    """Physical front-face size ranges of a kind of pack (metres) and the names its variants take."""

    width_m: tuple[float, float]
    height_m: tuple[float, float]
    variants: tuple[str, ...]


KINDS: dict[str, ProductKind] = {
    "cereal": ProductKind((0.19, 0.30), (0.20, 0.24), (
        "Original", "Honey", "Cocoa", "Berry", "Frosted", "Almond", "Oat Clusters", "Crunch", "Multigrain",
        "Cinnamon", "Raisin", "Banana")),
    "medicine": ProductKind((0.06, 0.12), (0.08, 0.14), (
        "200 mg", "Extra Strength", "Night", "Day", "Junior", "Rapid", "Liquid Gels", "Max", "Caplets",
        "Chewable", "500 mg", "Migraine")),
    "snacks": ProductKind((0.15, 0.28), (0.15, 0.24), (
        "Salted", "BBQ", "Sour Cream", "Jalapeno", "Cheddar", "Ranch", "Lime", "Spicy", "Classic", "Party Size",
        "Salsa", "Nacho")),
    "skincare": ProductKind((0.05, 0.10), (0.10, 0.20), (
        "Sensitive", "Hydrating", "SPF 30", "Fragrance Free", "Aloe", "Night Cream", "Daily", "Repair", "Men",
        "Cocoa Butter", "SPF 50", "Oil Free")),
    "flu": ProductKind((0.06, 0.12), (0.08, 0.15), (
        "Cold & Flu", "Cough", "Nasal", "Daytime", "Nighttime", "Honey Lemon", "Menthol", "Sinus", "Vapor",
        "Throat", "Cherry", "Max")),
    "drinks": ProductKind((0.08, 0.25), (0.12, 0.24), (
        "Cola", "Diet", "Zero", "Lemon-Lime", "Orange", "Cherry", "Ginger Ale", "Root Beer", "Grape", "Cream",
        "Lemon", "Vanilla")),
    "household": ProductKind((0.10, 0.25), (0.12, 0.24), (
        "Lavender", "Fresh", "Citrus", "Original", "Ultra", "Sensitive", "Pine", "Ocean", "Mega Pack", "Spring",
        "Unscented", "Lemon")),
    "pantry": ProductKind((0.08, 0.20), (0.10, 0.22), (
        "Classic", "Organic", "Whole", "Light", "Spicy", "Garlic", "Herb", "Tomato", "Family Size", "Mild",
        "Smoked", "Sweet")),
}  # fmt: skip

MODEL_KINDS = {
    "Cereal": "cereal",
    "Medicine": "medicine",
    "Superbowl": "snacks",
    "Skin care": "skincare",
    "Seasonal flu": "flu",
    "Soda": "drinks",
}

_LARGE_BY_KIND: dict[str, tuple[str, ...]] = {
    "cereal": ("Cereal", "Oatmeal", "Granola", "Breakfast bars", "Pancake mix", "Kids cereal", "Muesli",
               "Hot cereal", "Rice cakes", "Toaster pastries", "Cereal bars", "Health cereal", "Porridge",
               "Cornflakes", "Bran"),
    "medicine": ("Medicine", "Pain relief", "Allergy", "Digestive", "Vitamins", "First aid", "Sleep aids",
                 "Antacids", "Eye care", "Supplements", "Children's medicine", "Heartburn", "Laxatives",
                 "Foot care", "Diabetes care"),
    "snacks": ("Superbowl", "Chips", "Crackers", "Pretzels", "Popcorn", "Nuts", "Cookies", "Candy", "Chocolate",
               "Jerky", "Dips", "Tortilla chips", "Party snacks", "Trail mix", "Gum"),
    "skincare": ("Skin care", "Sun care", "Hair care", "Shampoo", "Deodorant", "Shaving", "Oral care",
                 "Cosmetics", "Body wash", "Hand soap", "Lip care", "Baby care", "Feminine care", "Men's care",
                 "Nail care"),
    "flu": ("Seasonal flu", "Cough and cold", "Throat drops", "Nasal care", "Thermometers", "Humidifier refills",
            "Tissues", "Chest rubs", "Immune support", "Sinus care", "Zinc", "Elderberry", "Electrolytes",
            "Cold sore", "Hand sanitiser"),
    "drinks": ("Soda", "Juice", "Water", "Sports drinks", "Energy drinks", "Iced tea", "Coffee", "Tea",
               "Sparkling water", "Mixers", "Drink mixes", "Kombucha", "Plant milk", "Cocoa", "Smoothies"),
    "household": ("Laundry", "Dish care", "Paper towels", "Trash bags", "Cleaning", "Air fresheners",
                  "Light bulbs", "Batteries", "Pet food", "Cat litter", "Storage bags", "Foil and wrap",
                  "Insect control", "Candles", "Party supplies"),
    "pantry": ("Pasta", "Rice", "Canned soup", "Canned vegetables", "Sauces", "Spices", "Baking", "Flour",
               "Sugar", "Oil and vinegar", "Condiments", "Peanut butter", "Jam", "Beans", "Asian foods"),
}  # fmt: skip

#: 120 department names of a full store, each with its kind.
LARGE_KINDS: dict[str, str] = {name: kind for kind, names in _LARGE_BY_KIND.items() for name in names}
LARGE_DEPARTMENTS: tuple[str, ...] = tuple(LARGE_KINDS)

#: Syllables that make pronounceable, made-up brand names.
BRAND_SYLLABLES = (
    "ka", "lo", "mi", "ro", "va", "ze", "tor", "bel", "nix", "qua", "dri", "fen", "gal", "hum", "jo", "kel",
    "lum", "mor", "nu", "pax", "ri", "sol", "tri", "vi", "wen", "xo", "yar", "zu", "bra", "cor", "da", "el",
)  # fmt: skip

#: Second words of some brand names.
BRAND_WORDS = (
    "Farms", "Labs", "Naturals", "Co", "Kitchen", "Pharma", "Valley", "Gold", "Select", "Pure", "Plus",
    "Classic", "Fresh", "Care", "Sun", "Max",
)  # fmt: skip


def department_kind(name: str, index: int) -> str:
    """Return the product kind of a department: from the model or large lists, else cycled by ``index``."""
    if name in MODEL_KINDS:
        return MODEL_KINDS[name]
    if name in LARGE_KINDS:
        return LARGE_KINDS[name]
    kinds = sorted(KINDS)
    return kinds[index % len(kinds)]
