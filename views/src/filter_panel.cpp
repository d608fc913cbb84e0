// SPDX-License-Identifier: GPL-3.0-or-later
#include "imuwb/views/filter_panel.h"

#include <QButtonGroup>
#include <QComboBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QRadioButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "imuwb/calib/ekf_gyro_noise.h"
#include "imuwb/device/filter_bank.h"
#include "imuwb/ekf_parameters.h"
#include "imuwb/filter_factory.h"
#include "imuwb/views/display_units.h"

namespace imuwb::views {

namespace {
const EkfParameter* findParameter(const QString& name) {
    for (const EkfParameter& p : ekfParameters())
        if (name == p.name) return &p;
    return nullptr;
}
}  // namespace

FilterPanel::FilterPanel(std::vector<device::FilterBank*> banks, QWidget* parent)
    : QWidget(parent), banks_(std::move(banks)) {
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    main_ = new QComboBox(this);
    comparison_ = new QComboBox(this);
    comparison_->addItem("none");
    for (const std::string& n : filterNames()) {
        main_->addItem(QString::fromStdString(n));
        comparison_->addItem(QString::fromStdString(n));
    }
    main_->setCurrentText(QString::fromStdString(banks_.front()->filterName(0)));
    main_->setToolTip(
        "paper: the EKF of Ye, Du, Wang (2012), kinetic acceleration as measurement noise; "
        "paper-naive: without that; robust: extended for real data; gyro: integration only");
    comparison_->setToolTip("a second filter on the same samples, drawn dotted in the plots");
    form->addRow("Filter", main_);
    form->addRow("Compare with", comparison_);
    layout->addLayout(form);
    auto* which = new QHBoxLayout;
    edited_ = new QButtonGroup(this);
    auto* edit_main = new QRadioButton("edit main", this);
    auto* edit_comparison = new QRadioButton("edit comparison", this);
    edit_main->setChecked(true);
    edited_->addButton(edit_main, 0);
    edited_->addButton(edit_comparison, 1);
    which->addWidget(edit_main);
    which->addWidget(edit_comparison);
    layout->addLayout(which);
    table_ = new QTableWidget(0, 3, this);
    table_->setHorizontalHeaderLabels({"parameter", "value", "unit"});
    // The unit stays in view: the value column takes what the name and the unit leave.
    table_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    table_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::Stretch);
    table_->horizontalHeader()->setSectionResizeMode(2, QHeaderView::ResizeToContents);
    table_->verticalHeader()->hide();
    table_->setToolTip("double-click a value to change it; it applies from the next sample");
    layout->addWidget(table_, 1);
    learned_ = new QLabel(this);
    learned_->setObjectName("learnedState");
    learned_->setWordWrap(true);
    learned_->setToolTip(
        "what each filter has estimated of this board as of the last sample shown: the gyro "
        "bias it subtracts, the magnetometer's delay behind the gyro it turns the readings by, "
        "and the gyro's scale error (docs/estimator.md)");
    layout->addWidget(learned_);
    auto* defaults = new QPushButton("Defaults", this);
    defaults->setToolTip("the selected filter's default parameters (docs/estimator.md)");
    profile_noise_ = new QPushButton("Gyro noise from profile", this);
    profile_noise_->setToolTip(
        "the applied profile's fitted gyro noise model as the EKF's white rate noise and its "
        "bias beta and sigma per axis (needs a profile with a gyroscope_noise section)");
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(defaults);
    buttons->addWidget(profile_noise_);
    layout->addLayout(buttons);
    status_ = new QLabel(this);
    status_->setWordWrap(true);
    layout->addWidget(status_);

    connect(main_, &QComboBox::currentTextChanged, this,
            [this](const QString& n) { setFilter(0, n); });
    connect(comparison_, &QComboBox::currentTextChanged, this,
            [this](const QString& n) { setFilter(1, n == "none" ? QString() : n); });
    connect(edited_, &QButtonGroup::idClicked, this, [this] { fillTable(); });
    connect(defaults, &QPushButton::clicked, this, [this] {
        const int slot = editedSlot();
        setFilter(slot, filterName(slot));
    });
    connect(profile_noise_, &QPushButton::clicked, this,
            [this] { useProfileGyroNoise(editedSlot()); });
    connect(table_, &QTableWidget::cellChanged, this, [this](int row, int column) {
        if (filling_ || column != 1) return;
        bool ok = false;
        const double v = table_->item(row, 1)->text().toDouble(&ok);
        // The parameter's name (as --set takes it) is kept beside the words shown.
        const QString name = table_->item(row, 0)->data(Qt::UserRole).toString();
        if (!ok) {
            status_->setText(name + ": '" + table_->item(row, 1)->text() + "' is not a number");
            fillTable();
            return;
        }
        setParameter(editedSlot(), name, v);
    });
    fillTable();
    calibrationChanged();
}

void FilterPanel::calibrationChanged() {
    const auto& profile = banks_.front()->calibration();
    profile_noise_->setEnabled(profile && profile->gyroscope_noise);
}

bool FilterPanel::useProfileGyroNoise(int slot) {
    const auto& profile = banks_.front()->calibration();
    auto config = banks_.front()->config(slot);
    if (!profile || !profile->gyroscope_noise || !config) {
        status_->setText(!config ? filterName(slot) + " has no parameters to set"
                                 : QString("the applied profile has no gyro noise model"));
        return false;
    }
    const std::vector<std::string> names =
        calib::applyGyroNoiseModel(*profile->gyroscope_noise, *config);
    for (device::FilterBank* b : banks_) b->setConfig(slot, *config);
    QString list;
    for (const std::string& n : names)
        list += (list.isEmpty() ? "" : ", ") + QString::fromStdString(n);
    status_->setText(filterName(slot) + ": " + (list.isEmpty() ? "nothing usable" : list) +
                     " from the profile");
    fillTable();
    emit changed();
    return !names.empty();
}

namespace {
// Rounded to `decimals` first, so that -0.001 is written 0.00 and not -0.00 (+ 0.0 turns -0 to 0).
double printable(double x, int decimals) {
    const double step = std::pow(10.0, decimals);
    return std::round(x * step) / step + 0.0;
}

QString signedTriple(const Vec3& v, double factor, int decimals) {
    QStringList parts;
    for (int i = 0; i < 3; ++i)
        parts << QString::asprintf("%+.*f", decimals, printable(v(i) * factor, decimals));
    return parts.join(" ");
}
}  // namespace

void FilterPanel::showLearned(const std::array<std::optional<device::LearnedState>, 2>& learned) {
    QStringList lines;
    for (int slot = 0; slot < 2; ++slot) {
        if (!learned[slot]) continue;
        const device::LearnedState& s = *learned[slot];
        QStringList parts;
        if (s.gyro_bias_radps)
            parts << "gyro bias " + signedTriple(*s.gyro_bias_radps, 180.0 / std::numbers::pi, 2) +
                         " °/s";
        if (s.mag_delay_s)
            parts << QString::asprintf("magnetometer %.1f ms behind the gyro",
                                       printable(*s.mag_delay_s * 1e3, 1));
        if (s.gyro_scale) parts << "gyro scale " + signedTriple(*s.gyro_scale, 100.0, 2) + " %";
        lines << "<b>" + filterName(slot).toHtmlEscaped() + "</b>: " +
                     (parts.isEmpty() ? QString("integrates the gyro, learns nothing")
                                      : parts.join("; "));
    }
    if (!lines.isEmpty()) learned_->setText(lines.join("<br>"));
}

QString FilterPanel::learnedText() const { return learned_->text(); }

int FilterPanel::editedSlot() const { return edited_->checkedId() == 1 ? 1 : 0; }

QString FilterPanel::filterName(int slot) const {
    return QString::fromStdString(banks_.front()->filterName(slot));
}

void FilterPanel::setFilter(int slot, const QString& name) {
    for (device::FilterBank* b : banks_) b->setFilter(slot, name.toStdString());
    QComboBox* combo = slot == 0 ? main_ : comparison_;
    const QString shown = name.isEmpty() ? QString("none") : name;
    if (combo->currentText() != shown) {
        const QSignalBlocker block(combo);
        combo->setCurrentText(shown);
    }
    status_->setText(name.isEmpty() ? "no comparison filter" : name + ": default parameters");
    learned_->clear();  // the next batch says what the new filters learn
    fillTable();
    emit changed();
}

bool FilterPanel::setParameter(int slot, const QString& name, double value) {
    const EkfParameter* p = findParameter(name);
    auto config = banks_.front()->config(slot);
    if (!p || !config) {
        status_->setText(!p ? "no parameter " + name
                            : filterName(slot) + " has no parameters to edit");
        return false;
    }
    try {
        checkEkfParameter(*p, value);
    } catch (const std::invalid_argument& e) {
        status_->setText(QString::fromStdString(e.what()) + ": not applied");
        fillTable();
        return false;
    }
    p->set(*config, value);
    for (device::FilterBank* b : banks_) b->setConfig(slot, *config);
    status_->setText(QString("%1 %2 = %3 %4 from now on")
                         .arg(filterName(slot), name)
                         .arg(value)
                         .arg(displayUnit(p->unit)));
    fillTable();
    emit changed();
    return true;
}

double FilterPanel::parameter(int slot, const QString& name) const {
    const EkfParameter* p = findParameter(name);
    const auto config = banks_.front()->config(slot);
    if (!p || !config) throw std::invalid_argument("no parameter " + name.toStdString());
    return p->get(*config);
}

void FilterPanel::fillTable() {
    filling_ = true;
    const auto config = banks_.front()->config(editedSlot());
    table_->setRowCount(0);
    if (config) {
        for (const EkfParameter& p : ekfParameters()) {
            const int r = table_->rowCount();
            table_->insertRow(r);
            // Words, not the snake_case name; the name (what --set takes) in the tooltip.
            auto* name = new QTableWidgetItem(QString(p.name).replace('_', ' '));
            name->setData(Qt::UserRole, QString(p.name));
            name->setFlags(name->flags() & ~Qt::ItemIsEditable);
            name->setToolTip(QString("%1 (--set %2=...)").arg(p.description, p.name));
            auto* value = new QTableWidgetItem(QString::number(p.get(*config), 'g', 6));
            value->setToolTip(QString("%1 [%2]").arg(p.description, displayUnit(p.unit)));
            auto* unit = new QTableWidgetItem(displayUnit(p.unit));
            unit->setFlags(unit->flags() & ~Qt::ItemIsEditable);
            table_->setItem(r, 0, name);
            table_->setItem(r, 1, value);
            table_->setItem(r, 2, unit);
        }
    }
    table_->setEnabled(config.has_value());
    filling_ = false;
}

}  // namespace imuwb::views
